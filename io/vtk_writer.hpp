#pragma once
// tearlab::io — ParaView output: one VTK XML unstructured grid (.vtu) per frame and a .pvd
// time-series index (OUT/series.pvd listing OUT/frames/series_NNNNNN.vtu).
//
// File format (the layout of VTK 9's vtkXMLUnstructuredGridWriter, read by ParaView and by
// vtkXMLUnstructuredGridReader, with which the tests read every frame back):
//   <VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64"
//            compressor="vtkZLibDataCompressor">, data mode "appended", raw (not base64) binary,
//   zlib-compressed in blocks of 32 KiB. Points are Float64 (3 x N), cells are VTK_VERTEX (1),
//   VTK_LINE (3), VTK_TRIANGLE (5), … with 64-bit connectivity. Real-valued fields are Float64
//   arrays; fields marked `is_integer` are Int32 arrays (flags, ids, counts). Field data holds a
//   Float64 "TimeValue" array (ParaView shows it as the frame time) plus one single-value string
//   array per entry of `Frame::field_data_strings` (e.g. {"units", "non-dimensional"}).
//
// Streaming: the file is written array by array and each array block by block, so a field or the
// points and line cells may be given as a function that makes its values on demand (TupleFill)
// instead of stored: a frame of the 411 281-site lattice then costs a few MB of memory instead of
// ~100 MB (VTK's own writer needs every array resident, which is why the writer is ours).
//
// Geometry and units follow the project conventions: sheet in the plane z = 0, x along the tool
// path, y across; lengths in units of the thickness h, stresses in E, time in t0 (non-dimensional
// unless the scenario says otherwise — state the units in `field_data_strings`).
//
// Crash safety: write_vtu writes the whole file to a temporary file in the same directory and
// renames it (io/json_summary.hpp, atomic_write_file), so a frame file is complete or absent.
// PvdSeries::add writes the frame first and then rewrites the .pvd atomically, so after a
// `kill -9` at any moment the .pvd is a valid index that lists only complete frames. A frame
// written but not yet listed is removed by PvdSeries::reopen.
//
// .pvd format (a ParaView "Collection"):
//   <?xml version="1.0"?>
//   <VTKFile type="Collection" version="0.1" byte_order="LittleEndian" header_type="UInt64">
//     <Collection>
//       <DataSet timestep="0.5" group="" part="0" file="frames/series_000001.vtu"/>
//     </Collection>
//   </VTKFile>
// with times printed with 17 significant digits (exact round trip) and file names relative to
// the directory holding the .pvd.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace tearlab::io {

/// VTK cell type ids used by tearlab (values of vtkCellType.h, repeated here so that callers
/// need no VTK header).
namespace vtk_cell {
inline constexpr int vertex = 1;
inline constexpr int poly_vertex = 2;
inline constexpr int line = 3;
inline constexpr int poly_line = 4;
inline constexpr int triangle = 5;
inline constexpr int quad = 9;
}  // namespace vtk_cell

/// Values made on demand: fill(first, n, out) writes the values of tuples first .. first + n - 1
/// to out, tuple-major (components * n doubles for a field, 3 * n for points). The writer calls
/// it for consecutive ranges of at most a few thousand tuples, once each, in order, on the
/// writing thread; whatever it reads must stay alive and unchanged until write_vtu returns.
using TupleFill = std::function<void(std::size_t first, std::size_t n, double* out)>;
/// Point ids of line cells made on demand: fill(first, n, out) writes the 2 * n point indices of
/// lines first .. first + n - 1 (out[2k], out[2k + 1]: the ends of line first + k).
using LineFill = std::function<void(std::size_t first, std::size_t n, std::int64_t* out)>;

/// One data array attached to the points or to the cells of a Frame.
/// Layout: tuple-major, `values[k * components + c]` is component c of point/cell k, so
/// values.size() == components * count. A column-major Eigen 3 x N matrix has exactly this layout.
/// Or `fill` set and `values` empty: the values are made on demand while the frame is written
/// (count = the frame's point or cell count).
/// `is_integer`: written as a VTK Int32 array; every value must then be an integer in the int
/// range (checked at write time). Otherwise written as Float64.
struct Field {
  std::string name;
  int components = 1;
  std::vector<double> values;
  bool is_integer = false;
  TupleFill fill;
  bool on_demand() const { return static_cast<bool>(fill); }
};

/// One output frame: an unstructured grid with point fields, cell fields and string field data.
///
/// points:       3 x N, column k = (x, y, z) of point k.
/// cell_types:   VTK cell type per cell (vtk_cell::line, …), size M.
/// cell_offsets: CSR row pointers, size M + 1 (or empty when M = 0): cell c uses
///               connectivity[cell_offsets[c] .. cell_offsets[c+1]), cell_offsets[0] = 0,
///               cell_offsets[M] = connectivity.size().
/// connectivity: point indices in [0, N).
/// point_fields: each with components * N values; cell_fields: each with components * M values.
/// field_data_strings: (key, value) pairs written as single-value vtkStringArray field data.
/// time:         frame time (written as field data "TimeValue" and, by PvdSeries, to the .pvd).
///
/// On demand instead (a lattice frame, see lines_on_demand): `points_fill` makes the coordinates
/// of `fill_points` points (then `points` is empty), `lines_fill` the ends of `fill_lines`
/// VTK_LINE cells (then the CSR arrays are empty). Ids and coordinates made on demand are checked
/// as they are written; a bad one aborts the write and leaves no file.
///
/// The add_* helpers check sizes and names immediately and throw std::invalid_argument naming the
/// field; validate() re-checks the whole frame (write_vtu calls it).
struct Frame {
  Eigen::Matrix3Xd points;
  std::vector<int> cell_types;
  std::vector<int64_t> cell_offsets;
  std::vector<int64_t> connectivity;
  std::vector<Field> point_fields, cell_fields;
  std::vector<std::pair<std::string, std::string>> field_data_strings;
  double time = 0;
  std::size_t fill_points = 0, fill_lines = 0;
  TupleFill points_fill;
  LineFill lines_fill;

  std::size_t point_count() const { return points_fill ? fill_points : static_cast<std::size_t>(points.cols()); }
  std::size_t cell_count() const { return lines_fill ? fill_lines : cell_types.size(); }

  /// Append a cell of `type` using the given point indices (extends the CSR arrays).
  Frame& add_cell(int type, std::initializer_list<int64_t> point_ids);

  /// Attach a general field (size, name and uniqueness checked; a field made on demand must have
  /// no stored values).
  Frame& add_point_field(Field f);
  Frame& add_cell_field(Field f);
  /// Scalar field, one value per point / cell.
  Frame& add_point_scalar(const std::string& name, const Eigen::Ref<const Eigen::VectorXd>& v);
  Frame& add_cell_scalar(const std::string& name, const Eigen::Ref<const Eigen::VectorXd>& v);
  /// k-component field given as a k x count matrix (column = one point / cell), e.g. a 3 x N
  /// velocity or a 6 x M stress in Voigt order (xx, yy, zz, yz, xz, xy).
  Frame& add_point_vector(const std::string& name, const Eigen::Ref<const Eigen::MatrixXd>& v);
  Frame& add_cell_vector(const std::string& name, const Eigen::Ref<const Eigen::MatrixXd>& v);
  /// Integer scalar field (flags, ids, counts), written as Int32.
  Frame& add_point_int(const std::string& name, const std::vector<int>& v);
  Frame& add_cell_int(const std::string& name, const std::vector<int>& v);
  /// Field of `components` values per point / cell made on demand by `fill` (see TupleFill).
  Frame& add_point_fill(const std::string& name, int components, TupleFill fill, bool is_integer = false);
  Frame& add_cell_fill(const std::string& name, int components, TupleFill fill, bool is_integer = false);
  /// String field data, e.g. add_string("units", "non-dimensional (h = 1, E = 1, rho = 1)").
  Frame& add_string(const std::string& key, const std::string& value);

  /// Check the whole frame: points finite, CSR arrays consistent, point ids in range, the point
  /// count of each known cell type (vertex 1, line 2, triangle 3, quad 4, poly_vertex >= 1,
  /// poly_line >= 2), field sizes, non-empty unique array names ("TimeValue" is reserved in the
  /// field data), integer fields integral. Throws std::invalid_argument naming the offender.
  void validate() const;
};

/// Points only, one VTK_VERTEX cell per point (e.g. tool or contact points). X: 3 x N.
Frame points_as_vertices(const Eigen::Ref<const Eigen::Matrix3Xd>& X);

/// Lattice frame: points X (3 x N) and one VTK_LINE cell per bond; bonds: 2 x M, column b holds
/// the two site indices of bond b (cell b = bond b, so per-bond data become cell fields).
Frame points_and_lines(const Eigen::Ref<const Eigen::Matrix3Xd>& X,
                       const Eigen::Ref<const Eigen::Matrix2Xi>& bonds);

/// The same lattice frame with points and bonds made on demand: n_points points whose coordinates
/// `points` makes, n_lines VTK_LINE cells whose ends `lines` makes (cell b = bond b). Nothing of
/// size N or M is stored; the fields attached with add_*_fill need not be either.
Frame lines_on_demand(std::size_t n_points, TupleFill points, std::size_t n_lines, LineFill lines);

/// Triangle mesh frame: vertices V (3 x N) and faces F (3 x M, column f = vertex indices of
/// triangle f, counter-clockwise seen from +z for the flat reference sheet, so the normal is +z).
Frame triangles(const Eigen::Ref<const Eigen::Matrix3Xd>& V,
                const Eigen::Ref<const Eigen::Matrix3Xi>& F);

/// Validate `frame` and write it to `path` (a .vtu file) atomically. `sync`: fsync file and
/// directory (see io/json_summary.hpp). Throws std::invalid_argument for an invalid frame and
/// std::runtime_error naming `path` when writing fails.
void write_vtu(const std::filesystem::path& path, const Frame& frame, bool sync = false);

/// One <DataSet> of a .pvd file: its time and file name relative to the .pvd's directory.
struct PvdEntry {
  double time = 0;
  std::string file;
};

/// Parse a .pvd file (ours or ParaView's) and return its DataSet entries in file order.
/// Throws std::runtime_error naming the path if it is missing or not a VTK Collection file.
std::vector<PvdEntry> read_pvd(const std::filesystem::path& pvd_path);

/// A growing ParaView time series: OUT/<name>.pvd indexing OUT/frames/<name>_NNNNNN.vtu
/// (6-digit zero-padded frame counter; more digits past 999999).
///
/// Frame times must not decrease (ParaView sorts by time; equal times are allowed but ParaView
/// then shows only one of them). Not thread-safe: call from one thread.
class PvdSeries {
 public:
  /// Start a new series in `out_dir` (created with its frames/ subfolder if missing).
  /// An existing <name>.pvd is replaced by an empty index at once, and existing frame files
  /// frames/<name>_<digits>.vtu and leftover temporary files of this series are deleted.
  /// `name` may contain letters, digits, '_', '-' and '.' only.
  explicit PvdSeries(const std::filesystem::path& out_dir, std::string name = "series", bool sync = false);

  /// Reopen an existing series for a restart: keep the entries of <name>.pvd whose time is
  /// <= keep_until_time and whose file exists, rewrite the .pvd if anything was dropped, and
  /// delete frame files frames/<name>_<digits>.vtu that are not kept (frames written after the
  /// last .pvd update before a crash, or after the restart time) and leftover temporary files.
  /// New frames continue the numbering after the highest kept frame number.
  /// When no <name>.pvd exists this behaves as the constructor (a new, empty series).
  static PvdSeries reopen(const std::filesystem::path& out_dir, std::string name = "series",
                          double keep_until_time = std::numeric_limits<double>::infinity(),
                          bool sync = false);

  /// Move-only: two objects appending to one index would overwrite each other's frames.
  PvdSeries(PvdSeries&&) = default;
  PvdSeries& operator=(PvdSeries&&) = default;
  PvdSeries(const PvdSeries&) = delete;
  PvdSeries& operator=(const PvdSeries&) = delete;

  /// Write `frame` as the next frame file (atomic), then rewrite the .pvd (atomic) listing all
  /// frames so far with their times. Returns the path of the frame file. Throws
  /// std::invalid_argument if frame.time is below the previous frame's time or the frame is
  /// invalid, std::runtime_error on I/O failure (the .pvd then still lists the earlier frames).
  std::filesystem::path add(const Frame& frame);

  const std::vector<PvdEntry>& entries() const { return entries_; }
  std::size_t size() const { return entries_.size(); }
  std::filesystem::path pvd_path() const;
  std::filesystem::path frames_dir() const;
  /// Path that frame number `index` has (or will have): frames/<name>_<index, 6 digits>.vtu.
  std::filesystem::path frame_path(std::size_t index) const;

 private:
  PvdSeries(const std::filesystem::path& out_dir, std::string name, bool sync, int /*tag: no init*/);
  void write_index() const;

  std::filesystem::path out_dir_;
  std::string name_;
  bool sync_ = false;
  std::vector<PvdEntry> entries_;
  std::size_t next_index_ = 0;
};

}  // namespace tearlab::io
