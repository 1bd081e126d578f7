#include "meshing/random_lattice.hpp"

#include "meshing/detail/geometry2d.hpp"
#include "meshing/detail/gmsh_session.hpp"
#include "meshing/detail/hilbert.hpp"
#include "meshing/detail/rng.hpp"

#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <memory>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace tearlab::meshing {

namespace {

using Vec2 = Eigen::Vector2d;

inline double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

inline std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint32_t>(std::min(a, b));
  const auto hi = static_cast<std::uint32_t>(std::max(a, b));
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

using detail::point_segment_distance;

// ------------------------------------------------------------------ boundary description
// A piece of a boundary loop: a polyline from one corner to the next corner, domain on its left.
// Flags of a point inside the polyline edge (u, v): vflags[u] & vflags[v]; the first vertex (the
// corner) has vflags[0]. offset: width of the strip of material between this boundary row and
// the physical boundary (slit faces only; 0 elsewhere).
struct Piece {
  std::vector<Vec2> poly;
  std::vector<std::uint8_t> vflags;
  double offset = 0.0;
};
using Loop = std::vector<Piece>;  // closed: each piece ends where the next one starts

struct Segment {
  int a, b;          // site indices, domain on the left of a -> b
  double clearance;  // minimum distance of interior sites from the segment
  double offset;     // strip width (see Piece)
};

struct BoundaryPlan {
  std::vector<Vec2> pts;
  std::vector<std::uint8_t> flags;
  std::vector<Segment> segs;
};

BoundaryPlan sample_boundary(const std::vector<Loop>& loops, double h, const LatticeOptions& opt) {
  BoundaryPlan plan;
  const double sb = opt.boundary_spacing * h;
  const double dmin = opt.min_spacing * h;
  for (const Loop& loop : loops) {
    const int first = static_cast<int>(plan.pts.size());
    std::vector<double> seg_offset;  // offset of the segment starting at each point of the loop
    for (const Piece& pc : loop) {
      const std::size_t nv = pc.poly.size();
      std::vector<double> s(nv, 0.0);  // arc length at the polyline vertices
      for (std::size_t k = 1; k < nv; ++k) s[k] = s[k - 1] + (pc.poly[k] - pc.poly[k - 1]).norm();
      const double len = s.back();
      long n = std::max(1L, std::lround(len / sb));
      while (n > 1 && len / static_cast<double>(n) < dmin * (1.0 - 1e-12)) --n;
      std::size_t e = 0;  // current polyline edge (e, e+1)
      for (long k = 0; k < n; ++k) {
        const double sk = len * static_cast<double>(k) / static_cast<double>(n);
        if (k == 0) {
          plan.pts.push_back(pc.poly[0]);
          plan.flags.push_back(pc.vflags[0]);
        } else {
          while (e + 2 < nv && s[e + 1] < sk) ++e;
          const double de = s[e + 1] - s[e];
          const double t = de > 0.0 ? std::clamp((sk - s[e]) / de, 0.0, 1.0) : 0.0;
          plan.pts.push_back(pc.poly[e] + t * (pc.poly[e + 1] - pc.poly[e]));  // exact on axis-aligned edges
          plan.flags.push_back(static_cast<std::uint8_t>(pc.vflags[e] & pc.vflags[e + 1]));
        }
        seg_offset.push_back(pc.offset);
      }
    }
    const int last = static_cast<int>(plan.pts.size());
    for (int i = first; i < last; ++i) {
      const int j = (i + 1 < last) ? i + 1 : first;
      const double len = (plan.pts[j] - plan.pts[i]).norm();
      plan.segs.push_back({i, j, std::max(opt.boundary_clearance * h, 0.5 * len),
                           seg_offset[static_cast<std::size_t>(i - first)]});
    }
  }
  return plan;
}

// ------------------------------------------------------------------ spatial grids
// Uniform grid of points with a linked list per cell (cell size >= the query radius).
class PointGrid {
 public:
  PointGrid(const Vec2& lo, const Vec2& hi, double cell, std::size_t capacity)
      : lo_(lo), cell_(cell) {
    nx_ = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)) + 1);
    ny_ = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)) + 1);
    head_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), -1);
    next_.reserve(capacity);
    pts_.reserve(capacity);
  }
  void insert(const Vec2& p) {
    const std::size_t c = cell_of(p);
    next_.push_back(head_[c]);
    head_[c] = static_cast<int>(pts_.size());
    pts_.push_back(p);
  }
  // True if some stored point lies strictly closer than r (r <= cell size) to p.
  bool any_within(const Vec2& p, double r) const {
    const double r2 = r * r;
    const int cx = ix(p.x()), cy = iy(p.y());
    for (int y = std::max(0, cy - 1); y <= std::min(ny_ - 1, cy + 1); ++y)
      for (int x = std::max(0, cx - 1); x <= std::min(nx_ - 1, cx + 1); ++x)
        for (int k = head_[static_cast<std::size_t>(y) * nx_ + x]; k >= 0;
             k = next_[static_cast<std::size_t>(k)])
          if ((pts_[static_cast<std::size_t>(k)] - p).squaredNorm() < r2) return true;
    return false;
  }

 private:
  int ix(double x) const { return std::clamp(static_cast<int>((x - lo_.x()) / cell_), 0, nx_ - 1); }
  int iy(double y) const { return std::clamp(static_cast<int>((y - lo_.y()) / cell_), 0, ny_ - 1); }
  std::size_t cell_of(const Vec2& p) const {
    return static_cast<std::size_t>(iy(p.y())) * static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(ix(p.x()));
  }
  Vec2 lo_;
  double cell_;
  int nx_ = 1, ny_ = 1;
  std::vector<int> head_, next_;
  std::vector<Vec2> pts_;
};

// Uniform grid of items with axis-aligned boxes, stored in CSR form: each item is listed in
// every cell its box overlaps, so a point query only visits its own cell.
class BoxGrid {
 public:
  BoxGrid(const Vec2& lo, const Vec2& hi, double cell, const std::vector<Vec2>& box_lo,
          const std::vector<Vec2>& box_hi)
      : lo_(lo), cell_(cell) {
    nx_ = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)) + 1);
    ny_ = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)) + 1);
    start_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<int> fill;
      if (pass == 1) {
        for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
        items_.assign(static_cast<std::size_t>(start_.back()), 0);
        fill.assign(start_.begin(), start_.end() - 1);
      }
      for (std::size_t i = 0; i < box_lo.size(); ++i) {
        const int x0 = ix(box_lo[i].x()), x1 = ix(box_hi[i].x());
        const int y0 = iy(box_lo[i].y()), y1 = iy(box_hi[i].y());
        for (int y = y0; y <= y1; ++y)
          for (int x = x0; x <= x1; ++x) {
            const std::size_t c = static_cast<std::size_t>(y) * nx_ + x;
            if (pass == 0)
              ++start_[c + 1];
            else
              items_[static_cast<std::size_t>(fill[c]++)] = static_cast<int>(i);
          }
      }
    }
  }
  template <class F>
  bool any_of(const Vec2& p, F&& pred) const {
    if (p.x() < lo_.x() || p.y() < lo_.y()) return false;
    const int x = static_cast<int>((p.x() - lo_.x()) / cell_);
    const int y = static_cast<int>((p.y() - lo_.y()) / cell_);
    if (x >= nx_ || y >= ny_) return false;
    const std::size_t c = static_cast<std::size_t>(y) * nx_ + x;
    for (int k = start_[c]; k < start_[c + 1]; ++k)
      if (pred(items_[static_cast<std::size_t>(k)])) return true;
    return false;
  }

 private:
  int ix(double x) const { return std::clamp(static_cast<int>((x - lo_.x()) / cell_), 0, nx_ - 1); }
  int iy(double y) const { return std::clamp(static_cast<int>((y - lo_.y()) / cell_), 0, ny_ - 1); }
  Vec2 lo_;
  double cell_;
  int nx_ = 1, ny_ = 1;
  std::vector<int> start_, items_;
};

// ------------------------------------------------------------------ the shared pipeline
using InsideFn = std::function<bool(const Vec2&)>;

Lattice build_lattice(const BoundaryPlan& plan, const InsideFn& inside, double area_target,
                      double h, std::uint64_t seed, const LatticeOptions& opt, const char* who) {
  const std::string ctx = who;
  const int nb = static_cast<int>(plan.pts.size());
  if (nb < 3) throw std::runtime_error(ctx + ": boundary has fewer than 3 sites");
  const double dmin = opt.min_spacing * h;

  Vec2 lo = plan.pts[0], hi = plan.pts[0];
  double max_seg = 0.0, max_clear = 0.0, strip_area = 0.0;
  for (const Vec2& p : plan.pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  for (const Segment& s : plan.segs) {
    const double len = (plan.pts[s.b] - plan.pts[s.a]).norm();
    max_seg = std::max(max_seg, len);
    max_clear = std::max(max_clear, s.clearance);
    strip_area += s.offset * len;
  }

  // Interior site count: one site per h^2 in the bulk (see LatticeOptions::boundary_site_area).
  const double nint_real = (area_target - strip_area) / (h * h) - nb * opt.boundary_site_area;
  const long n_int = std::max(0L, std::lround(nint_real));

  // ---------------- RSA
  PointGrid grid(lo, hi, dmin, static_cast<std::size_t>(nb + n_int));
  {
    PointGrid dup(lo, hi, std::max(dmin, 1e-3 * h), static_cast<std::size_t>(nb));
    for (const Vec2& p : plan.pts) {
      if (dup.any_within(p, 1e-3 * h))
        throw std::runtime_error(ctx + ": two boundary sites closer than 1e-3 h (boundary parts "
                                       "touch or are too close, e.g. a zero-width slit)");
      dup.insert(p);
      grid.insert(p);
    }
  }
  std::vector<Vec2> seg_lo, seg_hi;
  for (const Segment& s : plan.segs) {
    const Vec2& a = plan.pts[s.a];
    const Vec2& b = plan.pts[s.b];
    seg_lo.push_back(a.cwiseMin(b) - Vec2::Constant(s.clearance));
    seg_hi.push_back(a.cwiseMax(b) + Vec2::Constant(s.clearance));
  }
  const BoxGrid seg_grid(lo, hi, std::max(2.0 * h, max_clear), seg_lo, seg_hi);

  std::vector<Vec2> pts = plan.pts;
  pts.reserve(static_cast<std::size_t>(nb + n_int));
  detail::Rng rng(seed);
  const double max_candidates = opt.max_attempts_per_site * static_cast<double>(std::max(1L, n_int));
  double candidates = 0.0;
  for (long placed = 0; placed < n_int;) {
    if (candidates >= max_candidates) {
      std::ostringstream os;
      os << ctx << ": random sequential addition placed only " << placed << " of " << n_int
         << " interior sites after " << candidates << " candidates; min_spacing = "
         << opt.min_spacing << " h is too large for one site per h^2 (RSA jams near 0.834 h)";
      throw std::runtime_error(os.str());
    }
    candidates += 1.0;
    const Vec2 p(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()));
    if (!inside(p)) continue;
    if (seg_grid.any_of(p, [&](int k) {
          const Segment& s = plan.segs[static_cast<std::size_t>(k)];
          return point_segment_distance(p, plan.pts[s.a], plan.pts[s.b]) < s.clearance;
        }))
      continue;
    if (grid.any_within(p, dmin)) continue;
    grid.insert(p);
    pts.push_back(p);
    ++placed;
  }
  const int n_sites = static_cast<int>(pts.size());

  // ---------------- Hilbert order of the sites (before triangulating: gmsh is faster on
  // spatially sorted input, and all later indices are final)
  std::vector<int> perm(static_cast<std::size_t>(n_sites));  // new -> old
  {
    const double cell = h;
    const double ext = std::max(hi.x() - lo.x(), hi.y() - lo.y()) / cell + 1.0;
    int order = 1;
    while (order < 31 && static_cast<double>(std::uint64_t{1} << order) < ext) ++order;
    const std::uint32_t cmax = (std::uint32_t{1} << order) - 1;
    std::vector<std::uint64_t> key(static_cast<std::size_t>(n_sites));
    for (int i = 0; i < n_sites; ++i) {
      const Vec2& p = pts[static_cast<std::size_t>(i)];
      const auto cx = std::min(cmax, static_cast<std::uint32_t>(std::max(0.0, (p.x() - lo.x()) / cell)));
      const auto cy = std::min(cmax, static_cast<std::uint32_t>(std::max(0.0, (p.y() - lo.y()) / cell)));
      key[static_cast<std::size_t>(i)] = detail::hilbert_index(cx, cy, order);
    }
    std::iota(perm.begin(), perm.end(), 0);
    std::sort(perm.begin(), perm.end(), [&](int a, int b) {
      const auto ka = key[static_cast<std::size_t>(a)], kb = key[static_cast<std::size_t>(b)];
      return ka != kb ? ka < kb : a < b;
    });
  }
  std::vector<int> inv(static_cast<std::size_t>(n_sites));
  for (int i = 0; i < n_sites; ++i) inv[static_cast<std::size_t>(perm[static_cast<std::size_t>(i)])] = i;
  std::vector<Segment> segs = plan.segs;
  for (Segment& sg : segs) {
    sg.a = inv[static_cast<std::size_t>(sg.a)];
    sg.b = inv[static_cast<std::size_t>(sg.b)];
  }

  // ---------------- Delaunay triangulation with a ghost frame
  std::vector<Vec2> all(static_cast<std::size_t>(n_sites));
  for (int i = 0; i < n_sites; ++i) all[static_cast<std::size_t>(i)] = pts[static_cast<std::size_t>(perm[static_cast<std::size_t>(i)])];
  {
    const double m = std::max(2.0 * h, 2.0 * max_seg);
    const Vec2 glo = lo - Vec2::Constant(m), ghi = hi + Vec2::Constant(m);
    const int gx = std::max(2, static_cast<int>(std::ceil((ghi.x() - glo.x()) / h)));
    const int gy = std::max(2, static_cast<int>(std::ceil((ghi.y() - glo.y()) / h)));
    for (int i = 0; i < gx; ++i) {
      const double x = glo.x() + (ghi.x() - glo.x()) * i / gx;
      all.emplace_back(x, glo.y());
      all.emplace_back(glo.x() + ghi.x() - x, ghi.y());
    }
    for (int j = 0; j < gy; ++j) {
      const double y = glo.y() + (ghi.y() - glo.y()) * j / gy;
      all.emplace_back(ghi.x(), y);
      all.emplace_back(glo.x(), glo.y() + ghi.y() - y);
    }
  }
  std::vector<std::size_t> tri_tags;
  {
    std::vector<double> coord(2 * all.size());
    for (std::size_t i = 0; i < all.size(); ++i) {
      coord[2 * i] = all[i].x();
      coord[2 * i + 1] = all[i].y();
    }
    detail::GmshSession session;
    session.run(ctx + ": gmsh::model::mesh::triangulate",
                [&] { gmsh::model::mesh::triangulate(coord, tri_tags); });
  }
  const std::size_t n_tri_all = tri_tags.size() / 3;
  std::vector<std::array<int, 3>> tris(n_tri_all);
  std::vector<double> area2(n_tri_all);
  for (std::size_t t = 0; t < n_tri_all; ++t) {
    std::array<int, 3> v{};
    for (int k = 0; k < 3; ++k) {
      const std::size_t tag = tri_tags[3 * t + static_cast<std::size_t>(k)];
      if (tag < 1 || tag > all.size())
        throw std::runtime_error(ctx + ": gmsh returned an invalid node tag");
      v[static_cast<std::size_t>(k)] = static_cast<int>(tag - 1);
    }
    double a2 = cross2(all[v[1]] - all[v[0]], all[v[2]] - all[v[0]]);
    if (a2 < 0.0) {
      std::swap(v[1], v[2]);
      a2 = -a2;
    }
    tris[t] = v;
    area2[t] = a2;
  }

  // ---------------- adjacency: half-edges (t, k) = directed edge v[k] -> v[k+1]
  std::vector<std::pair<std::uint64_t, int>> he(3 * n_tri_all);
  for (std::size_t t = 0; t < n_tri_all; ++t)
    for (int k = 0; k < 3; ++k)
      he[3 * t + static_cast<std::size_t>(k)] = {
          edge_key(tris[t][static_cast<std::size_t>(k)], tris[t][static_cast<std::size_t>((k + 1) % 3)]),
          static_cast<int>(3 * t) + k};
  std::sort(he.begin(), he.end());
  std::vector<int> twin(3 * n_tri_all, -1);
  for (std::size_t i = 0; i < he.size();) {
    std::size_t j = i + 1;
    while (j < he.size() && he[j].first == he[i].first) ++j;
    if (j - i > 2) throw std::runtime_error(ctx + ": non-manifold triangulation from gmsh");
    if (j - i == 2) {
      twin[static_cast<std::size_t>(he[i].second)] = he[i + 1].second;
      twin[static_cast<std::size_t>(he[i + 1].second)] = he[i].second;
    }
    i = j;
  }
  auto find_edge = [&](std::uint64_t key) -> std::pair<std::size_t, std::size_t> {
    auto it = std::lower_bound(he.begin(), he.end(), std::make_pair(key, -1));
    std::size_t b = static_cast<std::size_t>(it - he.begin()), e = b;
    while (e < he.size() && he[e].first == key) ++e;
    return {b, e};
  };
  std::vector<char> constrained(3 * n_tri_all, 0);
  for (const Segment& s : segs) {
    const auto [b, e] = find_edge(edge_key(s.a, s.b));
    if (b == e) {
      std::ostringstream os;
      os << ctx << ": boundary segment (" << all[s.a].transpose() << ") - ("
         << all[s.b].transpose()
         << ") is not an edge of the Delaunay triangulation (boundary parts closer than the "
            "boundary spacing?)";
      throw std::runtime_error(os.str());
    }
    for (std::size_t i = b; i < e; ++i) constrained[static_cast<std::size_t>(he[i].second)] = 1;
  }

  // ---------------- inside/outside by parity flood fill from the ghost triangles
  std::vector<signed char> parity(n_tri_all, -1);
  std::vector<int> queue;
  for (std::size_t t = 0; t < n_tri_all; ++t)
    if (tris[t][0] >= n_sites || tris[t][1] >= n_sites || tris[t][2] >= n_sites) {
      parity[t] = 0;
      queue.push_back(static_cast<int>(t));
    }
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const int t = queue[q];
    for (int k = 0; k < 3; ++k) {
      const int h0 = 3 * t + k;
      const int tw = twin[static_cast<std::size_t>(h0)];
      if (tw < 0) continue;
      const int t2 = tw / 3;
      const signed char p2 =
          static_cast<signed char>(parity[static_cast<std::size_t>(t)] ^ constrained[static_cast<std::size_t>(h0)]);
      if (parity[static_cast<std::size_t>(t2)] < 0) {
        parity[static_cast<std::size_t>(t2)] = p2;
        queue.push_back(t2);
      } else if (parity[static_cast<std::size_t>(t2)] != p2) {
        throw std::runtime_error(ctx + ": inconsistent inside/outside classification (the "
                                       "boundary rows cross or touch)");
      }
    }
  }
  // Every boundary segment must have the sheet on its left.
  for (const Segment& s : segs) {
    const auto [b, e] = find_edge(edge_key(s.a, s.b));
    bool ok = false;
    for (std::size_t i = b; i < e; ++i) {
      const int h0 = he[i].second;
      const auto& tv = tris[static_cast<std::size_t>(h0 / 3)];
      if (tv[static_cast<std::size_t>(h0 % 3)] == s.a && parity[static_cast<std::size_t>(h0 / 3)] == 1) ok = true;
    }
    if (!ok) throw std::runtime_error(ctx + ": a boundary segment does not have the sheet on its left");
  }

  // ---------------- keep inside triangles with positive area, verify
  const double eps_area2 = 1e-12 * h * h;
  std::vector<std::array<int, 3>> kept;
  kept.reserve(n_tri_all);
  double tri_area = 0.0;
  std::vector<char> used(static_cast<std::size_t>(n_sites), 0);
  for (std::size_t t = 0; t < n_tri_all; ++t) {
    if (parity[t] != 1) continue;
    if (area2[t] <= eps_area2) continue;  // sliver from collinear sites: no area, no dual
    kept.push_back(tris[t]);
    tri_area += 0.5 * area2[t];
    for (int v : tris[t]) used[static_cast<std::size_t>(v)] = 1;
  }
  for (std::size_t t = 0; t < n_tri_all; ++t)
    if (parity[t] < 0) throw std::runtime_error(ctx + ": unclassified triangle");
  double poly_area = 0.0;
  for (const Segment& s : segs) poly_area += 0.5 * cross2(all[static_cast<std::size_t>(s.a)], all[static_cast<std::size_t>(s.b)]);
  if (std::abs(tri_area - poly_area) > 1e-9 * std::max(poly_area, h * h)) {
    std::ostringstream os;
    os.precision(12);
    os << ctx << ": triangulated area " << tri_area << " differs from the area " << poly_area
       << " enclosed by the boundary rows";
    throw std::runtime_error(os.str());
  }
  if (std::find(used.begin(), used.end(), 0) != used.end())
    throw std::runtime_error(ctx + ": a site belongs to no triangle");

  Lattice L;
  L.X.resize(3, n_sites);
  L.edge_flags.assign(static_cast<std::size_t>(n_sites), 0);
  for (int i = 0; i < n_sites; ++i) {
    const int o = perm[static_cast<std::size_t>(i)];
    L.X.col(i) << all[static_cast<std::size_t>(i)].x(), all[static_cast<std::size_t>(i)].y(), 0.0;
    if (o < nb) {  // boundary site: its edge bits, or OTHER when it lies on no named edge
      const std::uint8_t f = plan.flags[static_cast<std::size_t>(o)];
      L.edge_flags[static_cast<std::size_t>(i)] = f ? f : edge::OTHER;
    }
  }

  // ---------------- triangles: renumber, rotate smallest first (keeps CCW), sort
  L.triangles.resize(kept.size());
  for (std::size_t t = 0; t < kept.size(); ++t) {
    std::array<int, 3> v = kept[t];
    const auto m = std::min_element(v.begin(), v.end()) - v.begin();
    std::rotate(v.begin(), v.begin() + m, v.end());
    L.triangles[t] = v;
  }
  std::sort(L.triangles.begin(), L.triangles.end());

  // ---------------- circumcentric duals (Meyer et al. 2002, eq. 7)
  L.site_area.assign(static_cast<std::size_t>(n_sites), 0.0);
  std::vector<std::pair<std::uint64_t, double>> half_facets;
  half_facets.reserve(3 * L.triangles.size());
  for (const auto& tv : L.triangles) {
    Vec2 p[3];
    for (int k = 0; k < 3; ++k) p[k] = L.X.col(tv[static_cast<std::size_t>(k)]).head<2>();
    const double a2 = cross2(p[1] - p[0], p[2] - p[0]);
    for (int k = 0; k < 3; ++k) {
      const Vec2& pk = p[k];
      const Vec2& pi = p[(k + 1) % 3];
      const Vec2& pj = p[(k + 2) % 3];
      const double cot = (pi - pk).dot(pj - pk) / a2;  // cot of the angle at p_k
      const double l2 = (pj - pi).squaredNorm();       // squared length of the opposite edge
      const double d = 0.5 * std::sqrt(l2) * cot;      // signed half-facet
      half_facets.emplace_back(edge_key(tv[static_cast<std::size_t>((k + 1) % 3)], tv[static_cast<std::size_t>((k + 2) % 3)]), d);
      const double share = l2 * cot / 8.0;  // given to both ends of the opposite edge
      L.site_area[static_cast<std::size_t>(tv[static_cast<std::size_t>((k + 1) % 3)])] += share;
      L.site_area[static_cast<std::size_t>(tv[static_cast<std::size_t>((k + 2) % 3)])] += share;
    }
  }
  std::sort(half_facets.begin(), half_facets.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t i = 0; i < half_facets.size();) {
    std::size_t j = i;
    double d = 0.0;
    while (j < half_facets.size() && half_facets[j].first == half_facets[i].first) d += half_facets[j++].second;
    const std::uint64_t key = half_facets[i].first;
    L.bonds.push_back({static_cast<int>(key >> 32), static_cast<int>(key & 0xffffffffu)});
    L.bond_dual_length.push_back(d);
    i = j;
  }
  // Strips between slit face rows and the slit line (see header, step 5).
  for (const Segment& s : segs) {
    if (s.offset <= 0.0) continue;
    const int a = s.a, b = s.b;
    const double len = (all[static_cast<std::size_t>(b)] - all[static_cast<std::size_t>(a)]).norm();
    L.site_area[static_cast<std::size_t>(a)] += 0.5 * s.offset * len;
    L.site_area[static_cast<std::size_t>(b)] += 0.5 * s.offset * len;
    const std::array<int, 2> bond{std::min(a, b), std::max(a, b)};
    const auto it = std::lower_bound(L.bonds.begin(), L.bonds.end(), bond);
    L.bond_dual_length[static_cast<std::size_t>(it - L.bonds.begin())] += s.offset;
  }
  return L;
}

void check_options(const LatticeOptions& opt, double h, const char* who) {
  const std::string ctx = who;
  if (!(h > 0.0) || !std::isfinite(h)) throw std::invalid_argument(ctx + ": h must be > 0");
  if (!(opt.min_spacing > 0.0 && opt.min_spacing <= 1.0))
    throw std::invalid_argument(ctx + ": min_spacing must be in (0, 1] (units of h)");
  if (!(opt.boundary_spacing >= opt.min_spacing && opt.boundary_spacing <= 3.0))
    throw std::invalid_argument(ctx + ": boundary_spacing must be in [min_spacing, 3] (units of h)");
  if (!(opt.boundary_clearance >= 0.0 && opt.boundary_clearance <= 3.0))
    throw std::invalid_argument(ctx + ": boundary_clearance must be in [0, 3] (units of h)");
  if (!(opt.boundary_site_area >= 0.0 && opt.boundary_site_area <= 2.0))
    throw std::invalid_argument(ctx + ": boundary_site_area must be in [0, 2] (units of h^2)");
  if (!(opt.max_attempts_per_site >= 1.0))
    throw std::invalid_argument(ctx + ": max_attempts_per_site must be >= 1");
  if (!(opt.corner_angle_deg > 0.0 && opt.corner_angle_deg < 180.0))
    throw std::invalid_argument(ctx + ": corner_angle_deg must be in (0, 180)");
}

Piece straight(const Vec2& a, std::uint8_t fa, const Vec2& b, std::uint8_t fb, double offset = 0.0) {
  Piece p;
  p.poly = {a, b};
  p.vflags = {fa, fb};
  p.offset = offset;
  return p;
}

}  // namespace

// ====================================================================== sheet
Lattice make_random_lattice(const SheetGeometry& g, double h, std::uint64_t seed,
                            const LatticeOptions& opt) {
  const char* who = "make_random_lattice";
  check_options(opt, h, who);
  const double L = g.length, W = g.width;
  if (!(L >= 4.0 * h && W >= 4.0 * h && std::isfinite(L) && std::isfinite(W)))
    throw std::invalid_argument("make_random_lattice: length and width must be >= 4 h");
  if (g.notch_length < 0.0 || g.notch_width < 0.0)
    throw std::invalid_argument("make_random_lattice: notch_length and notch_width must be >= 0");

  using namespace edge;
  const Vec2 c00(0.0, -0.5 * W), c10(L, -0.5 * W), c11(L, 0.5 * W), c01(0.0, 0.5 * W);
  Loop loop;
  loop.push_back(straight(c00, X0 | Y0, c10, X1 | Y0));
  loop.push_back(straight(c10, X1 | Y0, c11, X1 | Y1));
  if (!g.has_notch()) {
    loop.push_back(straight(c11, X1 | Y1, c01, X0 | Y1));
    loop.push_back(straight(c01, X0 | Y1, c00, X0 | Y0));
  } else {
    const double xt = g.notch_length, w = g.notch_width, ny = g.notch_y;
    // Face rows: the true faces if the notch is wide enough, else at +-s_f (header, step 5).
    const double sf = 0.5 * std::max({w, opt.min_spacing * h, 0.6 * opt.boundary_spacing * h});
    const double t = sf - 0.5 * w;  // strip width between face row and true face
    const double ylo = ny - sf, yhi = ny + sf;
    if (xt > L - 2.0 * h)
      throw std::invalid_argument("make_random_lattice: notch_length must be <= length - 2 h");
    if (ylo < -0.5 * W + 2.0 * h || yhi > 0.5 * W - 2.0 * h)
      throw std::invalid_argument("make_random_lattice: the notch must leave >= 2 h of material "
                                  "on both sides");
    const Vec2 mh(0.0, yhi), th(xt, yhi), tl(xt, ylo), ml(0.0, ylo);
    loop.push_back(straight(c11, X1 | Y1, c01, X0 | Y1));
    loop.push_back(straight(c01, X0 | Y1, mh, X0 | NOTCH));
    loop.push_back(straight(mh, X0 | NOTCH, th, NOTCH, t));
    loop.push_back(straight(th, NOTCH, tl, NOTCH));
    loop.push_back(straight(tl, NOTCH, ml, X0 | NOTCH, t));
    loop.push_back(straight(ml, X0 | NOTCH, c00, X0 | Y0));
  }
  const BoundaryPlan plan = sample_boundary({loop}, h, opt);

  const bool notch = g.has_notch();
  const double xt = g.notch_length;
  const double sf = notch ? 0.5 * std::max({g.notch_width, opt.min_spacing * h,
                                            0.6 * opt.boundary_spacing * h})
                          : 0.0;
  const double ylo = g.notch_y - sf, yhi = g.notch_y + sf;
  const InsideFn inside = [=](const Vec2& p) {
    if (p.x() < 0.0 || p.x() > L || p.y() < -0.5 * W || p.y() > 0.5 * W) return false;
    if (notch && p.x() <= xt && p.y() >= ylo && p.y() <= yhi) return false;
    return true;
  };
  return build_lattice(plan, inside, g.area(), h, seed, opt, who);
}

// ====================================================================== user's mesh
Lattice make_random_lattice_in_mesh(const TriMesh& domain, double h, std::uint64_t seed,
                                    const LatticeOptions& opt) {
  const char* who = "make_random_lattice_in_mesh";
  check_options(opt, h, who);
  const int nv = domain.num_nodes();
  if (nv < 3 || domain.F.empty())
    throw std::invalid_argument("make_random_lattice_in_mesh: empty mesh");
  double zmax = 0.0, ext = 0.0;
  for (int i = 0; i < nv; ++i) {
    zmax = std::max(zmax, std::abs(domain.V(2, i)));
    ext = std::max({ext, std::abs(domain.V(0, i)), std::abs(domain.V(1, i))});
  }
  if (zmax > 1e-9 * std::max(ext, h))
    throw std::invalid_argument("make_random_lattice_in_mesh: the mesh must lie in the plane z = 0");
  auto P = [&](int i) { return Vec2(domain.V(0, i), domain.V(1, i)); };
  auto flag = [&](int i) {
    return domain.edge_flags.size() == static_cast<std::size_t>(nv) ? domain.edge_flags[static_cast<std::size_t>(i)]
                                                                     : std::uint8_t{0};
  };

  // CCW triangles (degenerate ones skipped) and their area.
  std::vector<std::array<int, 3>> F;
  double area = 0.0;
  for (const auto& f : domain.F) {
    for (int v : f)
      if (v < 0 || v >= nv) throw std::invalid_argument("make_random_lattice_in_mesh: bad node index");
    std::array<int, 3> t = f;
    double a2 = cross2(P(t[1]) - P(t[0]), P(t[2]) - P(t[0]));
    if (a2 == 0.0) continue;
    if (a2 < 0.0) {
      std::swap(t[1], t[2]);
      a2 = -a2;
    }
    F.push_back(t);
    area += 0.5 * a2;
  }
  if (F.empty()) throw std::invalid_argument("make_random_lattice_in_mesh: all triangles are degenerate");

  // Boundary edges: directed edges a -> b used by exactly one triangle (domain on the left).
  std::vector<std::pair<std::uint64_t, std::pair<int, int>>> edges;
  for (const auto& t : F)
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      edges.push_back({edge_key(a, b), {a, b}});
    }
  std::sort(edges.begin(), edges.end());
  std::vector<int> next(static_cast<std::size_t>(nv), -1);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].first == edges[i].first) ++j;
    if (j - i > 2) throw std::invalid_argument("make_random_lattice_in_mesh: non-manifold edge in the mesh");
    if (j - i == 1) {
      const auto [a, b] = edges[i].second;
      if (next[static_cast<std::size_t>(a)] >= 0)
        throw std::invalid_argument("make_random_lattice_in_mesh: the boundary touches itself at a node");
      next[static_cast<std::size_t>(a)] = b;
    }
    i = j;
  }

  // Loops, split at corners into pieces.
  const double corner_cos = std::cos(opt.corner_angle_deg * 3.14159265358979323846 / 180.0);
  std::vector<Loop> loops;
  std::vector<char> seen(static_cast<std::size_t>(nv), 0);
  for (int s0 = 0; s0 < nv; ++s0) {
    if (next[static_cast<std::size_t>(s0)] < 0 || seen[static_cast<std::size_t>(s0)]) continue;
    std::vector<int> cyc;
    for (int v = s0; !seen[static_cast<std::size_t>(v)]; v = next[static_cast<std::size_t>(v)]) {
      seen[static_cast<std::size_t>(v)] = 1;
      cyc.push_back(v);
      if (next[static_cast<std::size_t>(v)] < 0)
        throw std::invalid_argument("make_random_lattice_in_mesh: open boundary loop");
    }
    if (cyc.size() < 3) throw std::invalid_argument("make_random_lattice_in_mesh: degenerate boundary loop");
    const std::size_t n = cyc.size();
    std::vector<char> corner(n, 0);
    std::size_t best = 0;
    double best_cos = 2.0;
    for (std::size_t k = 0; k < n; ++k) {
      const int u = cyc[(k + n - 1) % n], v = cyc[k], w = cyc[(k + 1) % n];
      const Vec2 e1 = (P(v) - P(u)).normalized(), e2 = (P(w) - P(v)).normalized();
      const double c = e1.dot(e2);
      const bool bits_change = (flag(u) & flag(v)) != (flag(v) & flag(w));
      if (c < corner_cos || bits_change) corner[k] = 1;
      if (c < best_cos) {
        best_cos = c;
        best = k;
      }
    }
    if (std::find(corner.begin(), corner.end(), 1) == corner.end()) corner[best] = 1;
    std::size_t start = 0;
    while (!corner[start]) ++start;
    Loop loop;
    Piece cur;
    for (std::size_t m = 0; m <= n; ++m) {
      const std::size_t k = (start + m) % n;
      const int v = cyc[k];
      if (m > 0) {
        cur.poly.push_back(P(v));
        cur.vflags.push_back(flag(v));
        if (corner[k]) {
          loop.push_back(cur);
          cur = Piece{};
        }
      }
      if (m < n && corner[k]) {
        cur.poly = {P(v)};
        cur.vflags = {flag(v)};
      }
    }
    loops.push_back(loop);
  }
  const BoundaryPlan plan = sample_boundary(loops, h, opt);

  // Point location in the mesh (for "inside").
  Vec2 lo = P(F[0][0]), hi = lo;
  std::vector<Vec2> blo, bhi;
  for (const auto& t : F) {
    Vec2 a = P(t[0]), b = a;
    for (int v : t) {
      a = a.cwiseMin(P(v));
      b = b.cwiseMax(P(v));
    }
    blo.push_back(a);
    bhi.push_back(b);
    lo = lo.cwiseMin(a);
    hi = hi.cwiseMax(b);
  }
  const double cell = std::max(h, std::sqrt((hi - lo).prod() / static_cast<double>(F.size())) * 2.0);
  auto tri_grid = std::make_shared<BoxGrid>(lo, hi, cell, blo, bhi);
  auto tris = std::make_shared<std::vector<std::array<Vec2, 3>>>();
  tris->reserve(F.size());
  for (const auto& t : F) tris->push_back({P(t[0]), P(t[1]), P(t[2])});
  const InsideFn inside = [tri_grid, tris](const Vec2& p) {
    return tri_grid->any_of(p, [&](int k) {
      const auto& t = (*tris)[static_cast<std::size_t>(k)];
      return cross2(t[1] - t[0], p - t[0]) >= 0.0 && cross2(t[2] - t[1], p - t[1]) >= 0.0 &&
             cross2(t[0] - t[2], p - t[2]) >= 0.0;
    });
  };
  return build_lattice(plan, inside, area, h, seed, opt, who);
}

}  // namespace tearlab::meshing
