#include "meshing/fem_mesh.hpp"

#include "meshing/detail/gmsh_session.hpp"
#include "meshing/random_band.hpp"

#include <gmsh.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace tearlab::meshing {

namespace {

// gmsh's size in a random band, in units of band_size (see make_fem_mesh)
constexpr double kRandomBandFill = 1.1;

// Nodes and 3-node triangles of the current gmsh model, compacted to the nodes the triangles use
// (ascending tag order). tag_to_index receives the mapping (-1 for unused tags).
TriMesh read_current_model(std::vector<int>& tag_to_index) {
  std::vector<std::size_t> node_tags;
  std::vector<double> coord, param;
  gmsh::model::mesh::getNodes(node_tags, coord, param, -1, -1, true, false);
  std::vector<std::size_t> elem_tags, elem_nodes;
  gmsh::model::mesh::getElementsByType(2, elem_tags, elem_nodes);

  std::size_t max_tag = 0;
  for (std::size_t t : node_tags) max_tag = std::max(max_tag, t);
  std::vector<long> pos(max_tag + 1, -1);  // tag -> position in node_tags
  for (std::size_t i = 0; i < node_tags.size(); ++i) pos[node_tags[i]] = static_cast<long>(i);

  std::vector<char> used(max_tag + 1, 0);
  for (std::size_t t : elem_nodes) {
    if (t > max_tag || pos[t] < 0) throw std::runtime_error("triangle references an unknown node");
    used[t] = 1;
  }
  tag_to_index.assign(max_tag + 1, -1);
  int n = 0;
  for (std::size_t t = 0; t <= max_tag; ++t)
    if (used[t]) tag_to_index[t] = n++;

  TriMesh m;
  m.V.resize(3, n);
  for (std::size_t t = 0; t <= max_tag; ++t)
    if (used[t]) {
      const auto p = static_cast<std::size_t>(pos[t]);
      m.V.col(tag_to_index[t]) << coord[3 * p], coord[3 * p + 1], coord[3 * p + 2];
    }
  m.F.resize(elem_tags.size());
  for (std::size_t e = 0; e < elem_tags.size(); ++e)
    for (int k = 0; k < 3; ++k)
      m.F[e][static_cast<std::size_t>(k)] = tag_to_index[elem_nodes[3 * e + static_cast<std::size_t>(k)]];
  m.edge_flags.assign(static_cast<std::size_t>(n), 0);
  return m;
}

// Orient triangles CCW seen from +z if the mesh is planar (z = const).
void orient_ccw(TriMesh& m) {
  if (m.V.cols() == 0) return;
  const double zmin = m.V.row(2).minCoeff(), zmax = m.V.row(2).maxCoeff();
  const double ext = (m.V.topRows<2>().rowwise().maxCoeff() - m.V.topRows<2>().rowwise().minCoeff()).maxCoeff();
  if (zmax - zmin > 1e-9 * std::max(ext, 1e-300)) return;
  for (auto& f : m.F) {
    const Eigen::Vector2d a = m.V.col(f[0]).head<2>(), b = m.V.col(f[1]).head<2>(), c = m.V.col(f[2]).head<2>();
    const double a2 = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (a2 < 0.0) std::swap(f[1], f[2]);
  }
}

void groups_from_flags(TriMesh& m) {
  for (std::uint8_t b : {edge::X0, edge::X1, edge::Y0, edge::Y1, edge::NOTCH}) {
    std::vector<int> nodes;
    for (int i = 0; i < m.num_nodes(); ++i)
      if (m.edge_flags[static_cast<std::size_t>(i)] & b) nodes.push_back(i);
    m.node_groups[edge_bit_name(b)] = nodes;
  }
}

std::string lower_extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

TriMesh make_fem_mesh(const SheetGeometry& g, const FemMeshOptions& opt) {
  const double L = g.length, W = g.width;
  if (!(L > 0.0 && W > 0.0 && std::isfinite(L) && std::isfinite(W)))
    throw std::invalid_argument("make_fem_mesh: length and width must be > 0");
  if (!(opt.size > 0.0 && std::isfinite(opt.size)))
    throw std::invalid_argument("make_fem_mesh: size must be > 0");
  const bool notch = g.has_notch();
  const double xt = g.notch_length, w = g.notch_width, ny = g.notch_y;
  const double ylo = ny - 0.5 * w, yhi = ny + 0.5 * w;
  if (notch) {
    if (w < 0.0 || xt >= L) throw std::invalid_argument("make_fem_mesh: need 0 < notch_length < length, notch_width >= 0");
    if (ylo <= -0.5 * W || yhi >= 0.5 * W)
      throw std::invalid_argument("make_fem_mesh: the notch must lie strictly inside the width");
  }
  const bool slit = notch && w == 0.0;
  const bool band = opt.band_size > 0.0 && opt.band_size < opt.size && opt.band_halfwidth > 0.0;
  const double transition = opt.band_transition < 0.0 ? opt.band_halfwidth : opt.band_transition;

  detail::GmshSession session;
  TriMesh m;
  std::vector<int> tag_to_index;
  int slit_line = -1;
  session.run("make_fem_mesh", [&] {
    namespace geo = gmsh::model::geo;
    const double lc = opt.size;
    std::vector<std::array<double, 2>> poly;  // CCW outer loop
    poly.push_back({0.0, -0.5 * W});
    poly.push_back({L, -0.5 * W});
    poly.push_back({L, 0.5 * W});
    poly.push_back({0.0, 0.5 * W});
    if (notch && !slit) {
      poly.push_back({0.0, yhi});
      poly.push_back({xt, yhi});
      poly.push_back({xt, ylo});
      poly.push_back({0.0, ylo});
    } else if (slit) {
      poly.push_back({0.0, ny});
    }
    std::vector<int> pt, ln;
    for (const auto& p : poly) pt.push_back(geo::addPoint(p[0], p[1], 0.0, lc));
    for (std::size_t i = 0; i < pt.size(); ++i) ln.push_back(geo::addLine(pt[i], pt[(i + 1) % pt.size()]));
    int tip = -1;
    if (slit) {
      tip = geo::addPoint(xt, ny, 0.0, lc);
      slit_line = geo::addLine(pt.back(), tip);
    }
    // the band's box: the size field's, and where a random band's nodes go
    const double band_x0 = notch ? std::max(0.0, xt - opt.band_halfwidth) : 0.0;
    std::vector<int> band_points;
    if (band && opt.random_band) {
      RandomBandOptions ro;
      ro.x_min = band_x0;
      ro.x_max = L;
      ro.y_min = std::max(-0.5 * W, ny - opt.band_halfwidth);
      ro.y_max = std::min(0.5 * W, ny + opt.band_halfwidth);
      ro.spacing = opt.band_size;
      ro.seed = opt.band_seed;
      std::vector<Segment2> segs;
      for (std::size_t i = 0; i < poly.size(); ++i) segs.push_back({poly[i], poly[(i + 1) % poly.size()]});
      if (slit) segs.push_back({poly.back(), {xt, ny}});
      const auto inside = [&](double x, double y) {
        if (x <= 0.0 || x >= L || y <= -0.5 * W || y >= 0.5 * W) return false;
        return !(notch && !slit && x < xt && y > ylo && y < yhi);
      };
      for (const auto& p : random_band_nodes(ro, segs, inside))
        band_points.push_back(geo::addPoint(p[0], p[1], 0.0, opt.band_size));
    }
    const int loop = geo::addCurveLoop(ln);
    const int surf = geo::addPlaneSurface({loop});
    geo::synchronize();
    if (slit) gmsh::model::mesh::embed(1, {slit_line}, 2, surf);
    if (!band_points.empty()) gmsh::model::mesh::embed(0, band_points, 2, surf);

    gmsh::option::setNumber("Mesh.Algorithm", opt.algorithm);
    gmsh::option::setNumber("Mesh.ElementOrder", 1);
    gmsh::option::setNumber("Mesh.RecombineAll", 0);
    gmsh::option::setNumber("Mesh.MeshSizeMax", opt.size);
    if (band) {
      const int f = gmsh::model::mesh::field::add("Box");
      // a random band's own nodes already fill it at about band_size; gmsh's size 10 % above it
      // only fills the gaps between them (at band_size it inserted about 12 % more nodes than
      // gmsh's own band on the quick cylinder's sheet, 1 424 against 1 272, and the band's mean
      // edge came out 6 % short, 1.87 against 1.99: fem_mesh.hpp)
      gmsh::model::mesh::field::setNumber(f, "VIn", opt.random_band ? kRandomBandFill * opt.band_size : opt.band_size);
      gmsh::model::mesh::field::setNumber(f, "VOut", opt.size);
      gmsh::model::mesh::field::setNumber(f, "XMin", band_x0);
      gmsh::model::mesh::field::setNumber(f, "XMax", L);
      gmsh::model::mesh::field::setNumber(f, "YMin", ny - opt.band_halfwidth);
      gmsh::model::mesh::field::setNumber(f, "YMax", ny + opt.band_halfwidth);
      gmsh::model::mesh::field::setNumber(f, "ZMin", -1.0);
      gmsh::model::mesh::field::setNumber(f, "ZMax", 1.0);
      gmsh::model::mesh::field::setNumber(f, "Thickness", transition);
      gmsh::model::mesh::field::setAsBackgroundMesh(f);
      gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
      gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
      gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
    }
    gmsh::model::mesh::generate(2);
    m = read_current_model(tag_to_index);
  });
  if (m.F.empty()) throw std::runtime_error("make_fem_mesh: gmsh produced no triangles");
  orient_ccw(m);

  const double tol = 1e-9 * std::max(L, W);
  if (slit) {
    // Duplicate the nodes of the slit (x < notch_length) for the +y side.
    const int n0 = m.num_nodes();
    std::vector<int> dup(static_cast<std::size_t>(n0), -1);
    int n = n0;
    for (int i = 0; i < n0; ++i)
      if (std::abs(m.V(1, i) - ny) <= tol && m.V(0, i) < xt - tol) dup[static_cast<std::size_t>(i)] = n++;
    m.V.conservativeResize(3, n);
    for (int i = 0; i < n0; ++i)
      if (dup[static_cast<std::size_t>(i)] >= 0) m.V.col(dup[static_cast<std::size_t>(i)]) = m.V.col(i);
    for (auto& f : m.F) {
      const double yc = (m.V(1, f[0]) + m.V(1, f[1]) + m.V(1, f[2])) / 3.0;
      if (yc <= ny) continue;
      for (int& v : f)
        if (v < n0 && dup[static_cast<std::size_t>(v)] >= 0) v = dup[static_cast<std::size_t>(v)];
    }
  }
  m.edge_flags.assign(static_cast<std::size_t>(m.num_nodes()), 0);
  for (int i = 0; i < m.num_nodes(); ++i) {
    const double x = m.V(0, i), y = m.V(1, i);
    std::uint8_t b = 0;
    if (std::abs(x) <= tol) b |= edge::X0;
    if (std::abs(x - L) <= tol) b |= edge::X1;
    if (std::abs(y + 0.5 * W) <= tol) b |= edge::Y0;
    if (std::abs(y - 0.5 * W) <= tol) b |= edge::Y1;
    if (notch) {
      const bool on_face = (std::abs(y - ylo) <= tol || std::abs(y - yhi) <= tol) && x <= xt + tol;
      const bool on_tip = std::abs(x - xt) <= tol && y >= ylo - tol && y <= yhi + tol;
      if (on_face || on_tip) b |= edge::NOTCH;
    }
    m.edge_flags[static_cast<std::size_t>(i)] = b;
  }
  groups_from_flags(m);
  return m;
}

TriMesh load_mesh_file(const std::string& path) {
  const std::string ext = lower_extension(path);
  {
    std::ifstream f(path);
    if (!f.good()) throw std::runtime_error("load_mesh_file: cannot open '" + path + "'");
    // gmsh parses a .msh file that lacks a "$..." header as a .geo script; refuse it here.
    if (ext == "msh") {
      std::string word;
      f >> word;
      if (word.empty() || word[0] != '$')
        throw std::runtime_error("load_mesh_file: '" + path + "' is not a gmsh .msh file (no $MeshFormat header)");
    }
  }
  const bool needs_meshing =
      ext == "geo" || ext == "step" || ext == "stp" || ext == "brep" || ext == "iges" || ext == "igs";

  detail::GmshSession session;
  TriMesh m;
  std::vector<int> tag_to_index;
  const std::string ctx = "load_mesh_file('" + path + "')";
  session.run(ctx, [&] {
    session.reset_parser();
    gmsh::merge(path);  // not gmsh::open: see GmshSession::reset_parser
    const std::string err = session.logged_errors();
    if (!err.empty()) throw std::runtime_error(ctx + ": gmsh could not read the file: " + err);
    if (needs_meshing) gmsh::model::mesh::generate(2);
    m = read_current_model(tag_to_index);
    if (m.F.empty()) return;

    // physical points, curves and surfaces (a name used in several dimensions: the union)
    gmsh::vectorpair groups;
    gmsh::model::getPhysicalGroups(groups, -1);
    for (const auto& [dim, tag] : groups) {
      if (dim > 2) continue;
      std::string name;
      gmsh::model::getPhysicalName(dim, tag, name);
      if (name.empty()) name = std::string(dim == 0 ? "point_" : dim == 1 ? "curve_" : "surface_") + std::to_string(tag);
      std::vector<std::size_t> tags;
      std::vector<double> coord;
      gmsh::model::mesh::getNodesForPhysicalGroup(dim, tag, tags, coord);
      std::vector<int>& nodes = m.node_groups[name];
      for (std::size_t t : tags)
        if (t < tag_to_index.size() && tag_to_index[t] >= 0) nodes.push_back(tag_to_index[t]);
      std::sort(nodes.begin(), nodes.end());
      nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
      if (const std::uint8_t bit = dim == 1 ? edge_bit_from_name(name) : std::uint8_t{0})
        for (int v : nodes) m.edge_flags[static_cast<std::size_t>(v)] |= bit;
    }
  });
  // Boundary nodes (on an edge used by one triangle) without a named edge get OTHER.
  {
    std::vector<std::pair<std::uint64_t, int>> edges;
    for (std::size_t t = 0; t < m.F.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        const auto a = static_cast<std::uint64_t>(m.F[t][static_cast<std::size_t>(k)]);
        const auto b = static_cast<std::uint64_t>(m.F[t][static_cast<std::size_t>((k + 1) % 3)]);
        edges.push_back({std::min(a, b) << 32 | std::max(a, b), 0});
      }
    std::sort(edges.begin(), edges.end());
    for (std::size_t i = 0; i < edges.size();) {
      std::size_t j = i + 1;
      while (j < edges.size() && edges[j].first == edges[i].first) ++j;
      if (j - i == 1)
        for (const std::uint64_t v : {edges[i].first >> 32, edges[i].first & 0xffffffffu})
          if (m.edge_flags[v] == 0) m.edge_flags[v] = edge::OTHER;
      i = j;
    }
  }
  if (m.F.empty()) {
    std::string msg = "load_mesh_file: '" + path + "' contains no 3-node triangles";
    const std::string err = session.logged_errors();
    if (!err.empty()) msg += " (gmsh: " + err + ")";
    if (ext == "msh")
      msg += " (note: when a model defines physical groups, gmsh saves only the elements that "
             "belong to one; add a Physical Surface or set Mesh.SaveAll = 1)";
    throw std::runtime_error(msg);
  }
  orient_ccw(m);
  return m;
}

}  // namespace tearlab::meshing
