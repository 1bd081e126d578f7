#pragma once
// tearlab::validation — crack paths from the broken bonds of a run (OUT/crack_path.csv).
//
// Input: one CrackPoint per broken bond (lattice) or deleted element (FEM): its midpoint in the
// REFERENCE configuration, the time and tool displacement when it broke, and its mode. A crack
// shows up as a band 1–3 h wide of such points; isolated broken bonds and small damaged patches
// also occur. Points are unordered.
//
// Rules (all lengths after resolve(): in the CSV length unit; (s, n) = tool-path frame, setup.hpp):
//
// 1. Clusters. Points closer than link_distance (in x, y; z is ignored — the reference sheet is
//    flat) are linked; a cluster is a connected component of this graph (grid hashing with cell
//    size link_distance + union–find, O(N)). A cluster is NOISE if it has fewer than
//    min_cluster_points points or if its bounding box in (s, n) is smaller than
//    min_cluster_extent on both sides. Noise points get cluster label -1.
//
// 2. Bins and bands. s is cut into bins of width bin_width: bin k = floor(s / bin_width), the same
//    grid for every cluster (so fronts of different clusters share bins). Within a cluster and a
//    bin, the points sorted by n are split into BANDS wherever two successive n differ by more
//    than band_gap; bands with fewer than min_band_points points are dropped. A band gives one
//    FrontPoint: s = median s, n = median n of its points (medians make the front robust to
//    the band width and to stray bonds), plus its n extent, point count, median time and median
//    tool displacement.
//
// 3. One or two cracks per cluster. A cluster with >= 2 bands in at least two_band_fraction of
//    its occupied bins holds TWO cracks (two fronts either side of a tongue joined somewhere,
//    e.g. at its apex): in each bin with >= 2 bands the lowest-n band goes to the "lower" crack
//    and the highest-n band to the "upper" crack (inner bands are ignored); a bin with one band
//    goes to the crack whose front at the nearest two-band bin (in s) is nearer in n, or to both
//    when the two distances differ by less than band_gap (the cracks have merged there).
//    Any other cluster is ONE crack; in a bin with several bands it takes the band with the
//    most points (ties: the one nearest the previous front point in n).
//    So: two cracks = two large clusters, or one cluster that at a given s spans two bands.
//
// 4. Crack length (Crack::length): the polyline through the front points in s order plus the
//    two end caps (s_min of its points to the first front point, last front point to s_max),
//    so a straight crack of extent ℓ has length ℓ. Noise in the medians lengthens a jagged
//    polyline by ~ Σ Δn² / (2 bin_width), a few % for bins of a few h.
//
// 5. Main path (main_path()): the longest crack (by s extent), extended by every other crack
//    (longest first) whose s-range overlaps the path built so far by at most join_overlap; where
//    bins coincide the longer crack's point is kept. This joins a single crack that a dynamic
//    burst split into pieces; parallel cracks (a tongue) are not joined.

#include <cstddef>
#include <filesystem>
#include <vector>

#include "validation/setup.hpp"

namespace tearlab::validation {

/// One broken bond / deleted element (a row of crack_path.csv).
struct CrackPoint {
  double x = 0.0, y = 0.0, z = 0.0;  ///< reference midpoint [h]
  double time = 0.0;                 ///< time it broke [h/c]
  double tool_displacement = 0.0;    ///< tool travel when it broke [h]
  int mode = 1;                      ///< 1 tensile, 2 shear
};

/// Read crack_path.csv (columns located by name: x, y, z, time, tool_displacement, mode; z, time,
/// tool_displacement and mode are optional and default to 0, 0, 0, 1). Throws std::runtime_error
/// (from io::read_csv, or naming the missing x / y column).
std::vector<CrackPoint> read_crack_points(const std::filesystem::path& path);

/// A point of a crack front (rule 2).
struct FrontPoint {
  long bin = 0;             ///< s-bin index k = floor(s / bin_width)
  double s = 0.0, n = 0.0;  ///< medians of the band's points [h]
  double x = 0.0, y = 0.0;  ///< the same point in reference coordinates [h]
  double n_min = 0.0, n_max = 0.0;  ///< n extent of the band [h]
  std::size_t count = 0;            ///< points in the band
  double time = 0.0;                ///< median break time [h/c]
  double tool_displacement = 0.0;   ///< median tool displacement at break [h]
};

/// One crack: a polyline in the reference configuration, ordered by s.
struct Crack {
  std::vector<FrontPoint> path;  ///< one point per occupied bin, increasing s
  int cluster = -1;              ///< index into CrackFronts::clusters
  int side = 0;                  ///< 0: the cluster's only crack; +1 upper, -1 lower of a two-crack cluster
  std::size_t points = 0;        ///< points in the bands assigned to it
  double s_min = 0.0, s_max = 0.0;  ///< s extent of those points [h]
  double length = 0.0;           ///< rule 4 [h]
  double mean_n = 0.0;           ///< mean n of the front points [h]
};

/// Summary of one kept cluster.
struct ClusterInfo {
  std::size_t points = 0;
  double s_min = 0.0, s_max = 0.0, n_min = 0.0, n_max = 0.0;  ///< bounding box in (s, n) [h]
  std::size_t bins = 0;           ///< occupied bins (after dropping small bands)
  std::size_t two_band_bins = 0;  ///< bins with >= 2 bands
  std::size_t max_bands = 0;      ///< most bands in one bin
  int cracks = 0;                 ///< 1 or 2 (rule 3)
};

/// Result of extract_crack_fronts.
struct CrackFronts {
  std::vector<int> label;             ///< per input point: kept-cluster index, or -1 (noise)
  std::size_t clusters_found = 0;     ///< connected components before the noise filter
  std::size_t noise_points = 0;       ///< points in noise clusters
  std::vector<ClusterInfo> clusters;  ///< kept clusters, largest first
  std::vector<Crack> cracks;          ///< all cracks, longest (s extent) first
  double bin_width = 0.0;             ///< [h] the bin width used
};

/// Rules 1–4 applied to `points` with resolved `options` (resolve()) in `frame`.
/// Cost O(N log N). An empty input gives an empty result.
CrackFronts extract_crack_fronts(const std::vector<CrackPoint>& points, const PathFrame& frame,
                                 const Options& options);

/// Connected components of the points (x, y) with linking distance `link` (rule 1 before the
/// noise filter): component index per point, components numbered 0.. in order of first point.
std::vector<int> connected_components(const std::vector<Eigen::Vector2d>& xy, double link);

/// Rule 5: the main path of a set of cracks (empty if there are none). `overlap` = join_overlap.
std::vector<FrontPoint> main_path(const std::vector<Crack>& cracks, double overlap);

/// Length of a polyline through `path` (in s order) plus end caps to s_min and s_max (rule 4).
double polyline_length(const std::vector<FrontPoint>& path, double s_min, double s_max);

}  // namespace tearlab::validation
