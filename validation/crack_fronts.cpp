#include "validation/crack_fronts.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "io/csv_writer.hpp"

namespace tearlab::validation {

namespace {

/// Median of `v` (the mean of the two middle values for an even count); `v` is reordered.
double median_of(std::vector<double>& v) {
  if (v.empty()) return kNaN;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  const double hi = v[m];
  if (v.size() % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m));
  return 0.5 * (lo + hi);
}

/// Union–find with path halving and union by size.
struct DisjointSets {
  std::vector<int> parent, size;
  explicit DisjointSets(std::size_t n) : parent(n), size(n, 1) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int i) {
    while (parent[static_cast<std::size_t>(i)] != i) {
      auto& p = parent[static_cast<std::size_t>(i)];
      p = parent[static_cast<std::size_t>(p)];
      i = p;
    }
    return i;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (size[static_cast<std::size_t>(a)] < size[static_cast<std::size_t>(b)]) std::swap(a, b);
    parent[static_cast<std::size_t>(b)] = a;
    size[static_cast<std::size_t>(a)] += size[static_cast<std::size_t>(b)];
  }
};

/// A band of one cluster in one bin, before assignment to a crack.
struct Band {
  FrontPoint fp;
  double s_lo = 0.0, s_hi = 0.0;  // s extent of its points
};

struct BinBands {
  long bin = 0;
  std::vector<Band> bands;  // increasing n
};

Band make_band(long bin, const std::vector<std::size_t>& idx, const std::vector<double>& s,
               const std::vector<double>& n, const std::vector<CrackPoint>& pts, const PathFrame& frame) {
  std::vector<double> vs, vn, vt, vu;
  vs.reserve(idx.size());
  vn.reserve(idx.size());
  vt.reserve(idx.size());
  vu.reserve(idx.size());
  Band b;
  b.s_lo = b.fp.n_min = std::numeric_limits<double>::infinity();
  b.s_hi = b.fp.n_max = -std::numeric_limits<double>::infinity();
  for (std::size_t i : idx) {
    vs.push_back(s[i]);
    vn.push_back(n[i]);
    vt.push_back(pts[i].time);
    vu.push_back(pts[i].tool_displacement);
    b.s_lo = std::min(b.s_lo, s[i]);
    b.s_hi = std::max(b.s_hi, s[i]);
    b.fp.n_min = std::min(b.fp.n_min, n[i]);
    b.fp.n_max = std::max(b.fp.n_max, n[i]);
  }
  b.fp.bin = bin;
  b.fp.count = idx.size();
  b.fp.s = median_of(vs);
  b.fp.n = median_of(vn);
  b.fp.time = median_of(vt);
  b.fp.tool_displacement = median_of(vu);
  const Eigen::Vector2d p = frame.xy(b.fp.s, b.fp.n);
  b.fp.x = p.x();
  b.fp.y = p.y();
  return b;
}

void add_band(Crack& c, const Band& b) {
  if (c.path.empty()) {
    c.s_min = b.s_lo;
    c.s_max = b.s_hi;
  } else {
    c.s_min = std::min(c.s_min, b.s_lo);
    c.s_max = std::max(c.s_max, b.s_hi);
  }
  c.path.push_back(b.fp);
  c.points += b.fp.count;
}

void finish_crack(Crack& c) {
  c.length = polyline_length(c.path, c.s_min, c.s_max);
  double sum = 0.0;
  for (const auto& p : c.path) sum += p.n;
  c.mean_n = c.path.empty() ? 0.0 : sum / static_cast<double>(c.path.size());
}

}  // namespace

std::vector<CrackPoint> read_crack_points(const std::filesystem::path& path) {
  const io::CsvTable t = io::read_csv(path);
  auto col = [&](const char* name) -> long {
    for (std::size_t i = 0; i < t.names.size(); ++i)
      if (t.names[i] == name) return static_cast<long>(i);
    return -1;
  };
  const long cx = col("x"), cy = col("y"), cz = col("z"), ct = col("time"), cu = col("tool_displacement"),
             cm = col("mode");
  if (cx < 0 || cy < 0)
    throw std::runtime_error("tearlab::validation::read_crack_points: '" + path.string() +
                             "' has no 'x' and 'y' columns");
  std::vector<CrackPoint> out(static_cast<std::size_t>(t.data.rows()));
  for (Eigen::Index r = 0; r < t.data.rows(); ++r) {
    CrackPoint& p = out[static_cast<std::size_t>(r)];
    p.x = t.data(r, cx);
    p.y = t.data(r, cy);
    if (cz >= 0) p.z = t.data(r, cz);
    if (ct >= 0) p.time = t.data(r, ct);
    if (cu >= 0) p.tool_displacement = t.data(r, cu);
    if (cm >= 0) p.mode = static_cast<int>(std::lround(t.data(r, cm)));
  }
  return out;
}

std::vector<int> connected_components(const std::vector<Eigen::Vector2d>& xy, double link) {
  if (!(link > 0.0)) throw std::invalid_argument("tearlab::validation::connected_components: link must be positive");
  const std::size_t N = xy.size();
  DisjointSets ds(N);
  auto cell_of = [&](const Eigen::Vector2d& p) {
    return std::pair<std::int64_t, std::int64_t>(static_cast<std::int64_t>(std::floor(p.x() / link)),
                                                 static_cast<std::int64_t>(std::floor(p.y() / link)));
  };
  auto key = [](std::int64_t cx, std::int64_t cy) {
    return (static_cast<std::uint64_t>(cx) * 0x9E3779B97F4A7C15ull) ^ static_cast<std::uint64_t>(cy);
  };
  struct Cell {
    std::int64_t cx, cy;
    std::vector<int> members;
  };
  std::unordered_map<std::uint64_t, std::vector<Cell>> grid;
  grid.reserve(N);
  auto find_cell = [&](std::int64_t cx, std::int64_t cy) -> const std::vector<int>* {
    auto it = grid.find(key(cx, cy));
    if (it == grid.end()) return nullptr;
    for (const auto& c : it->second)
      if (c.cx == cx && c.cy == cy) return &c.members;
    return nullptr;
  };
  const double link2 = link * link;
  for (std::size_t i = 0; i < N; ++i) {
    if (!xy[i].allFinite()) continue;
    const auto [cx, cy] = cell_of(xy[i]);
    // link to the points already inserted in the 3x3 neighbourhood (each pair is seen once)
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        if (const auto* m = find_cell(cx + dx, cy + dy))
          for (int j : *m)
            if ((xy[i] - xy[static_cast<std::size_t>(j)]).squaredNorm() < link2) ds.unite(static_cast<int>(i), j);
    auto& bucket = grid[key(cx, cy)];
    bool placed = false;
    for (auto& c : bucket)
      if (c.cx == cx && c.cy == cy) {
        c.members.push_back(static_cast<int>(i));
        placed = true;
      }
    if (!placed) bucket.push_back(Cell{cx, cy, {static_cast<int>(i)}});
  }
  std::vector<int> comp(N, -1);
  std::unordered_map<int, int> number;
  for (std::size_t i = 0; i < N; ++i) {
    const int r = ds.find(static_cast<int>(i));
    auto it = number.find(r);
    if (it == number.end()) it = number.emplace(r, static_cast<int>(number.size())).first;
    comp[i] = it->second;
  }
  return comp;
}

double polyline_length(const std::vector<FrontPoint>& path, double s_min, double s_max) {
  if (path.empty()) return 0.0;
  double len = std::max(0.0, path.front().s - s_min) + std::max(0.0, s_max - path.back().s);
  for (std::size_t i = 1; i < path.size(); ++i)
    len += std::hypot(path[i].s - path[i - 1].s, path[i].n - path[i - 1].n);
  return len;
}

CrackFronts extract_crack_fronts(const std::vector<CrackPoint>& points, const PathFrame& frame,
                                 const Options& opt) {
  CrackFronts out;
  out.bin_width = opt.bin_width;
  const std::size_t N = points.size();
  out.label.assign(N, -1);
  if (N == 0) return out;
  if (!(opt.bin_width > 0.0) || !(opt.band_gap >= 0.0))
    throw std::invalid_argument("tearlab::validation::extract_crack_fronts: options not resolved (call resolve())");

  std::vector<Eigen::Vector2d> xy(N);
  std::vector<double> s(N), n(N);
  for (std::size_t i = 0; i < N; ++i) {
    xy[i] = Eigen::Vector2d(points[i].x, points[i].y);
    s[i] = frame.s(points[i].x, points[i].y);
    n[i] = frame.n(points[i].x, points[i].y);
  }
  const std::vector<int> comp = connected_components(xy, opt.link_distance);
  const int ncomp = N ? *std::max_element(comp.begin(), comp.end()) + 1 : 0;
  out.clusters_found = static_cast<std::size_t>(ncomp);
  std::vector<std::vector<std::size_t>> members(static_cast<std::size_t>(ncomp));
  for (std::size_t i = 0; i < N; ++i)
    if (xy[i].allFinite()) members[static_cast<std::size_t>(comp[i])].push_back(i);

  // ---- rule 1: noise filter; kept clusters largest first
  std::vector<std::size_t> kept;
  for (std::size_t c = 0; c < members.size(); ++c) {
    const auto& m = members[c];
    if (m.empty()) continue;
    double s_lo = s[m[0]], s_hi = s[m[0]], n_lo = n[m[0]], n_hi = n[m[0]];
    for (std::size_t i : m) {
      s_lo = std::min(s_lo, s[i]);
      s_hi = std::max(s_hi, s[i]);
      n_lo = std::min(n_lo, n[i]);
      n_hi = std::max(n_hi, n[i]);
    }
    if (m.size() < opt.min_cluster_points || std::max(s_hi - s_lo, n_hi - n_lo) < opt.min_cluster_extent) {
      out.noise_points += m.size();
      continue;
    }
    kept.push_back(c);
  }
  std::stable_sort(kept.begin(), kept.end(),
                   [&](std::size_t a, std::size_t b) { return members[a].size() > members[b].size(); });

  for (std::size_t k = 0; k < kept.size(); ++k) {
    const auto& m = members[kept[k]];
    const int cid = static_cast<int>(k);
    for (std::size_t i : m) out.label[i] = cid;

    ClusterInfo info;
    info.points = m.size();
    info.s_min = info.n_min = std::numeric_limits<double>::infinity();
    info.s_max = info.n_max = -std::numeric_limits<double>::infinity();
    for (std::size_t i : m) {
      info.s_min = std::min(info.s_min, s[i]);
      info.s_max = std::max(info.s_max, s[i]);
      info.n_min = std::min(info.n_min, n[i]);
      info.n_max = std::max(info.n_max, n[i]);
    }

    // ---- rule 2: bins and bands
    std::vector<std::pair<long, std::size_t>> order;  // (bin, point) sorted by bin, then n
    order.reserve(m.size());
    for (std::size_t i : m) order.emplace_back(static_cast<long>(std::floor(s[i] / opt.bin_width)), i);
    std::sort(order.begin(), order.end(), [&](const auto& a, const auto& b) {
      return a.first != b.first ? a.first < b.first : n[a.second] < n[b.second];
    });
    std::vector<BinBands> bins;
    for (std::size_t a = 0; a < order.size();) {
      std::size_t e = a;
      while (e < order.size() && order[e].first == order[a].first) ++e;
      BinBands bb;
      bb.bin = order[a].first;
      std::vector<std::size_t> cur;
      for (std::size_t q = a; q < e; ++q) {
        const std::size_t i = order[q].second;
        if (!cur.empty() && n[i] - n[cur.back()] > opt.band_gap) {
          if (cur.size() >= opt.min_band_points) bb.bands.push_back(make_band(bb.bin, cur, s, n, points, frame));
          cur.clear();
        }
        cur.push_back(i);
      }
      if (cur.size() >= opt.min_band_points) bb.bands.push_back(make_band(bb.bin, cur, s, n, points, frame));
      if (!bb.bands.empty()) {
        info.max_bands = std::max(info.max_bands, bb.bands.size());
        if (bb.bands.size() >= 2) ++info.two_band_bins;
        bins.push_back(std::move(bb));
      }
      a = e;
    }
    info.bins = bins.size();

    // ---- rule 3: one or two cracks
    const bool two = info.bins > 0 && info.two_band_bins > 0 &&
                     static_cast<double>(info.two_band_bins) >= opt.two_band_fraction * static_cast<double>(info.bins);
    info.cracks = bins.empty() ? 0 : (two ? 2 : 1);
    if (!two) {
      Crack c;
      c.cluster = cid;
      for (const auto& bb : bins) {
        std::size_t pick = 0;
        for (std::size_t q = 1; q < bb.bands.size(); ++q) {
          const auto& bq = bb.bands[q].fp;
          const auto& bp = bb.bands[pick].fp;
          if (bq.count > bp.count) {
            pick = q;
          } else if (bq.count == bp.count && !c.path.empty() &&
                     std::abs(bq.n - c.path.back().n) < std::abs(bp.n - c.path.back().n)) {
            pick = q;
          }
        }
        add_band(c, bb.bands[pick]);
      }
      if (!c.path.empty()) {
        finish_crack(c);
        out.cracks.push_back(std::move(c));
      }
    } else {
      Crack lower, upper;
      lower.cluster = upper.cluster = cid;
      lower.side = -1;
      upper.side = +1;
      // fronts at the two-band bins, to resolve the single-band bins
      std::vector<std::size_t> two_idx;
      for (std::size_t q = 0; q < bins.size(); ++q)
        if (bins[q].bands.size() >= 2) two_idx.push_back(q);
      for (std::size_t q = 0; q < bins.size(); ++q) {
        const auto& bb = bins[q];
        if (bb.bands.size() >= 2) {
          add_band(lower, bb.bands.front());
          add_band(upper, bb.bands.back());
          continue;
        }
        // nearest two-band bin in s (bin index distance; the earlier one on ties)
        auto it = std::lower_bound(two_idx.begin(), two_idx.end(), q);
        std::size_t ref = (it == two_idx.end()) ? two_idx.back() : *it;
        if (it != two_idx.begin()) {
          const std::size_t prev = *(it - 1);
          if (it == two_idx.end() || bb.bin - bins[prev].bin <= bins[ref].bin - bb.bin) ref = prev;
        }
        const double d_lo = std::abs(bb.bands[0].fp.n - bins[ref].bands.front().fp.n);
        const double d_up = std::abs(bb.bands[0].fp.n - bins[ref].bands.back().fp.n);
        if (std::abs(d_lo - d_up) < opt.band_gap) {
          add_band(lower, bb.bands[0]);
          add_band(upper, bb.bands[0]);
        } else if (d_lo < d_up) {
          add_band(lower, bb.bands[0]);
        } else {
          add_band(upper, bb.bands[0]);
        }
      }
      for (Crack* c : {&lower, &upper})
        if (!c->path.empty()) {
          finish_crack(*c);
          out.cracks.push_back(std::move(*c));
        }
    }
    out.clusters.push_back(info);
  }
  std::stable_sort(out.cracks.begin(), out.cracks.end(),
                   [](const Crack& a, const Crack& b) { return a.s_max - a.s_min > b.s_max - b.s_min; });
  return out;
}

std::vector<FrontPoint> main_path(const std::vector<Crack>& cracks, double overlap) {
  std::vector<std::size_t> order(cracks.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return cracks[a].s_max - cracks[a].s_min > cracks[b].s_max - cracks[b].s_min;
  });
  std::map<long, FrontPoint> by_bin;
  std::vector<std::pair<double, double>> taken;  // s-intervals of the cracks joined so far
  for (std::size_t idx : order) {
    const Crack& c = cracks[idx];
    if (c.path.empty()) continue;
    double ov = 0.0;
    for (const auto& [lo, hi] : taken) ov += std::max(0.0, std::min(hi, c.s_max) - std::max(lo, c.s_min));
    if (!taken.empty() && ov > overlap) continue;
    taken.emplace_back(c.s_min, c.s_max);
    for (const auto& p : c.path) by_bin.emplace(p.bin, p);  // keeps an existing (longer crack's) point
  }
  std::vector<FrontPoint> out;
  out.reserve(by_bin.size());
  for (const auto& kv : by_bin) out.push_back(kv.second);
  return out;
}

}  // namespace tearlab::validation
