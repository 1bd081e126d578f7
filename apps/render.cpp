#include "apps/render.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkColorTransferFunction.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkWindowToImageFilter.h>
#include <vtkXMLUnstructuredGridReader.h>

#include "apps/harness.hpp"
#include "contact/scenario_tool.hpp"
#include "io/json_summary.hpp"
#include "io/scenario.hpp"
#include "io/spec.hpp"
#include "io/vtk_writer.hpp"

namespace tearlab::app {

namespace fs = std::filesystem;

namespace {

constexpr const char* kUnderXvfb = "TEARLAB_RENDER_UNDER_XVFB";
constexpr const char* kDefaultField = "stretching_energy_density";

/// The executable `prog` found on PATH, or an empty path.
fs::path on_path(const std::string& prog) {
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::string p(path);
  std::size_t a = 0;
  while (a <= p.size()) {
    const std::size_t b = std::min(p.find(':', a), p.size());
    const fs::path cand = fs::path(p.substr(a, b - a)) / prog;
    if (::access(cand.c_str(), X_OK) == 0) return cand;
    a = b + 1;
  }
  return {};
}

// ------------------------------------------------------------------ options

struct Size {
  int w = 1280, h = 720;
};

Size parse_size(const std::string& s) {
  Size z;
  char x = 0;
  int n = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%n", &z.w, &x, &z.h, &n) != 3 || (x != 'x' && x != 'X') ||
      static_cast<std::size_t>(n) != s.size() || z.w < 16 || z.h < 16 || z.w > 8192 || z.h > 8192)
    throw io::SpecError("--size", 0, "", fmt::format("'{}' is not WIDTHxHEIGHT with 16..8192 pixels each", s));
  return z;
}

std::optional<std::array<double, 2>> parse_range(const std::string& s) {
  if (s.empty()) return std::nullopt;
  std::array<double, 2> r{};
  int n = 0;
  if (std::sscanf(s.c_str(), "%lf:%lf%n", &r[0], &r[1], &n) != 2 || static_cast<std::size_t>(n) != s.size() ||
      !std::isfinite(r[0]) || !std::isfinite(r[1]) || !(r[0] < r[1]))
    throw io::SpecError("--range", 0, "", fmt::format("'{}' is not LO:HI with LO < HI", s));
  return r;
}

// ------------------------------------------------------------------ frames

vtkSmartPointer<vtkUnstructuredGrid> read_frame(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw io::SpecError(file.string(), 0, "", "frame file not found");
  vtkNew<vtkXMLUnstructuredGridReader> r;
  r->SetFileName(file.c_str());
  r->Update();
  vtkSmartPointer<vtkUnstructuredGrid> g = r->GetOutput();
  if (!g || g->GetNumberOfPoints() == 0) throw std::runtime_error(file.string() + ": cannot read the frame (no points)");
  return g;
}

std::string field_string(vtkUnstructuredGrid* g, const char* key) {
  auto* a = vtkStringArray::SafeDownCast(g->GetFieldData()->GetAbstractArray(key));
  return a && a->GetNumberOfValues() > 0 ? a->GetValue(0) : std::string();
}

/// The value of tuple k of `a`: the component for one component, the magnitude otherwise.
double value_of(vtkDataArray* a, vtkIdType k) {
  const int nc = a->GetNumberOfComponents();
  if (nc == 1) return a->GetComponent(k, 0);
  double s = 0;
  for (int c = 0; c < nc; ++c) s += a->GetComponent(k, c) * a->GetComponent(k, c);
  return std::sqrt(s);
}

std::vector<std::string> array_names(vtkUnstructuredGrid* g) {
  std::vector<std::string> n;
  for (int i = 0; i < g->GetPointData()->GetNumberOfArrays(); ++i)
    if (g->GetPointData()->GetArrayName(i)) n.push_back(g->GetPointData()->GetArrayName(i));
  for (int i = 0; i < g->GetCellData()->GetNumberOfArrays(); ++i)
    if (g->GetCellData()->GetArrayName(i)) n.push_back(g->GetCellData()->GetArrayName(i));
  return n;
}

// ------------------------------------------------------------------ lattice faces

/// The faces of the lattice: face f has the sites site[3 f .. 3 f + 2] and the bonds (line cells)
/// bond[3 f .. 3 f + 2] along its edges.
struct LatticeFaces {
  std::vector<vtkIdType> site, bond;
  std::size_t count() const { return site.size() / 3; }
};

/// Faces from the bond graph in the reference configuration `ref` (3 x N, row-major by point):
/// for every bond (i, j) and each side of it, the common neighbour k of least |(x_j - x_i) x
/// (x_k - x_i)| (in the plane of the reference sheet, z = 0) closes a face; each face is kept
/// once, from its bond of smallest id. For the lattice's triangulation (every edge a bond) a
/// larger 3-cycle on the same side encloses the face, so the least area is the face; the count
/// is checked against Euler's formula in tests/app/test_render.cpp.
LatticeFaces lattice_faces(vtkUnstructuredGrid* g, const std::vector<double>& ref) {
  const vtkIdType n = g->GetNumberOfPoints(), m = g->GetNumberOfCells();
  std::vector<std::array<vtkIdType, 2>> ends(static_cast<std::size_t>(m), {-1, -1});
  std::vector<std::vector<std::pair<vtkIdType, vtkIdType>>> adj(static_cast<std::size_t>(n));  // (neighbour, bond)
  for (vtkIdType c = 0; c < m; ++c) {
    if (g->GetCellType(c) != io::vtk_cell::line) continue;
    vtkIdType np = 0;
    const vtkIdType* pts = nullptr;
    g->GetCellPoints(c, np, pts);
    if (np != 2 || pts[0] == pts[1]) continue;
    ends[static_cast<std::size_t>(c)] = {pts[0], pts[1]};
    adj[static_cast<std::size_t>(pts[0])].push_back({pts[1], c});
    adj[static_cast<std::size_t>(pts[1])].push_back({pts[0], c});
  }
  for (auto& a : adj) std::sort(a.begin(), a.end());
  auto bond_of = [&](vtkIdType a, vtkIdType b) -> vtkIdType {
    const auto& l = adj[static_cast<std::size_t>(a)];
    auto it = std::lower_bound(l.begin(), l.end(), std::make_pair(b, vtkIdType(-1)));
    return it != l.end() && it->first == b ? it->second : -1;
  };
  auto X = [&](vtkIdType k, int c) { return ref[3 * static_cast<std::size_t>(k) + static_cast<std::size_t>(c)]; };
  LatticeFaces f;
  for (vtkIdType c = 0; c < m; ++c) {
    const auto [i, j] = ends[static_cast<std::size_t>(c)];
    if (i < 0) continue;
    const double ex = X(j, 0) - X(i, 0), ey = X(j, 1) - X(i, 1);
    std::array<vtkIdType, 2> best{-1, -1};
    std::array<double, 2> best_area{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    const auto& li = adj[static_cast<std::size_t>(i)];
    const auto& lj = adj[static_cast<std::size_t>(j)];
    // common neighbours of i and j (both lists sorted by neighbour id)
    std::size_t a = 0, b = 0;
    while (a < li.size() && b < lj.size()) {
      if (li[a].first < lj[b].first) ++a;
      else if (lj[b].first < li[a].first) ++b;
      else {
        const vtkIdType k = li[a].first;
        const double cr = ex * (X(k, 1) - X(i, 1)) - ey * (X(k, 0) - X(i, 0));
        const int side = cr > 0 ? 0 : 1;
        if (cr != 0 && std::abs(cr) < best_area[side]) {
          best_area[side] = std::abs(cr);
          best[side] = k;
        }
        ++a;
        ++b;
      }
    }
    for (vtkIdType k : best) {
      if (k < 0) continue;
      const vtkIdType bik = bond_of(i, k), bjk = bond_of(j, k);
      if (bik < 0 || bjk < 0 || std::min(bik, bjk) < c) continue;  // kept from its smallest bond
      f.site.insert(f.site.end(), {i, j, k});
      f.bond.insert(f.bond.end(), {c, bjk, bik});
    }
  }
  return f;
}

/// Reference coordinates of the sites: the point array reference_position, or the points minus
/// displacement, or the points of `first` (the series' first frame, written at t = 0).
std::vector<double> reference_points(vtkUnstructuredGrid* g, const fs::path& first) {
  const vtkIdType n = g->GetNumberOfPoints();
  std::vector<double> r(3 * static_cast<std::size_t>(n));
  if (vtkDataArray* a = g->GetPointData()->GetArray("reference_position"); a && a->GetNumberOfComponents() == 3) {
    for (vtkIdType k = 0; k < n; ++k)
      for (int c = 0; c < 3; ++c) r[3 * static_cast<std::size_t>(k) + static_cast<std::size_t>(c)] = a->GetComponent(k, c);
    return r;
  }
  if (vtkDataArray* u = g->GetPointData()->GetArray("displacement"); u && u->GetNumberOfComponents() == 3) {
    for (vtkIdType k = 0; k < n; ++k) {
      double p[3];
      g->GetPoint(k, p);
      for (int c = 0; c < 3; ++c)
        r[3 * static_cast<std::size_t>(k) + static_cast<std::size_t>(c)] = p[c] - u->GetComponent(k, c);
    }
    return r;
  }
  vtkSmartPointer<vtkUnstructuredGrid> g0 = read_frame(first);
  if (g0->GetNumberOfPoints() != n) throw std::runtime_error(first.string() + ": the first frame has another number of sites");
  for (vtkIdType k = 0; k < n; ++k) g0->GetPoint(k, &r[3 * static_cast<std::size_t>(k)]);
  return r;
}

// ------------------------------------------------------------------ the scene of one frame

struct Scene {
  vtkSmartPointer<vtkPolyData> surface, marks, tool, substrate;
  bool point_scalars = true;  // the surface's scalars are point data (else cell data)
  bool has_scalars = false;
  double lo = 0, hi = 0;      // data range of the drawn values (finite)
  std::string solver;
  std::size_t cracks = 0;     // broken bonds / deleted elements
  const char* crack_word = "";
};

struct RunContext {
  fs::path outdir;
  std::vector<io::PvdEntry> entries;
  std::optional<io::Scenario> scenario;
  std::optional<contact::Tool> tool;
  std::string name;  // the scenario's name (its file stem), else the directory's
  std::string field;
  bool field_explicit = false;
  std::optional<LatticeFaces> faces;  // lattice runs, built from the first frame rendered
  bool quiet = false;
};

void append_value(vtkDoubleArray* out, double v, Scene& sc) {
  out->InsertNextValue(v);
  if (!std::isfinite(v)) return;
  if (!sc.has_scalars) {
    sc.lo = sc.hi = v;
    sc.has_scalars = true;
  }
  sc.lo = std::min(sc.lo, v);
  sc.hi = std::max(sc.hi, v);
}

Scene build_scene(RunContext& rc, std::size_t k) {
  const fs::path file = rc.outdir / rc.entries[k].file;
  vtkSmartPointer<vtkUnstructuredGrid> g = read_frame(file);
  Scene sc;
  sc.solver = field_string(g, "solver");
  const bool lattice = sc.solver == "lattice" || (sc.solver.empty() && g->GetCellData()->GetArray("broken"));
  if (sc.solver.empty()) sc.solver = lattice ? "lattice" : "fem";

  // the field to colour by
  vtkDataArray* pf = nullptr;
  vtkDataArray* cf = nullptr;
  if (!rc.field.empty()) {
    pf = g->GetPointData()->GetArray(rc.field.c_str());
    if (!pf) cf = g->GetCellData()->GetArray(rc.field.c_str());
    if (!pf && !cf && rc.field_explicit) {
      std::string names;
      for (const auto& nm : array_names(g)) names += (names.empty() ? "" : ", ") + nm;
      throw io::SpecError("--field", 0, "",
                          fmt::format("no array '{}' in {} (arrays: {})", rc.field, file.string(), names));
    }
  }

  vtkNew<vtkPoints> pts;
  pts->DeepCopy(g->GetPoints());
  sc.surface = vtkSmartPointer<vtkPolyData>::New();
  sc.surface->SetPoints(pts);
  vtkNew<vtkCellArray> polys;
  vtkNew<vtkDoubleArray> values;
  values->SetName(rc.field.c_str());
  sc.marks = vtkSmartPointer<vtkPolyData>::New();
  sc.marks->SetPoints(pts);
  vtkNew<vtkCellArray> marks;

  if (lattice) {
    sc.crack_word = "broken bonds";
    vtkDataArray* broken = g->GetCellData()->GetArray("broken");
    if (!rc.faces) {
      rc.faces = lattice_faces(g, reference_points(g, rc.outdir / rc.entries.front().file));
      if (!rc.quiet)
        std::printf("render: lattice of %lld sites and %lld bonds: %zu faces\n",
                    static_cast<long long>(g->GetNumberOfPoints()), static_cast<long long>(g->GetNumberOfCells()),
                    rc.faces->count());
    }
    const LatticeFaces& F = *rc.faces;
    auto intact = [&](vtkIdType b) { return !broken || broken->GetComponent(b, 0) == 0; };
    for (std::size_t f = 0; f < F.count(); ++f) {
      if (!intact(F.bond[3 * f]) || !intact(F.bond[3 * f + 1]) || !intact(F.bond[3 * f + 2])) continue;
      const vtkIdType ids[3] = {F.site[3 * f], F.site[3 * f + 1], F.site[3 * f + 2]};
      polys->InsertNextCell(3, ids);
      if (cf) {
        double s = 0;
        for (int e = 0; e < 3; ++e) s += value_of(cf, F.bond[3 * f + static_cast<std::size_t>(e)]);
        append_value(values, s / 3, sc);
      }
    }
    if (broken) {
      std::vector<char> mark(static_cast<std::size_t>(g->GetNumberOfPoints()), 0);
      for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c) {
        if (broken->GetComponent(c, 0) == 0 || g->GetCellType(c) != io::vtk_cell::line) continue;
        ++sc.cracks;
        vtkIdType np = 0;
        const vtkIdType* p = nullptr;
        g->GetCellPoints(c, np, p);
        for (vtkIdType e = 0; e < np; ++e) mark[static_cast<std::size_t>(p[e])] = 1;
      }
      for (vtkIdType q = 0; q < static_cast<vtkIdType>(mark.size()); ++q)
        if (mark[static_cast<std::size_t>(q)]) marks->InsertNextCell(1, &q);
    }
    sc.marks->SetVerts(marks);
  } else {
    sc.crack_word = "deleted elements";
    vtkDataArray* deleted = g->GetCellData()->GetArray("deleted");
    for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c) {
      if (g->GetCellType(c) != io::vtk_cell::triangle) continue;
      vtkIdType np = 0;
      const vtkIdType* p = nullptr;
      g->GetCellPoints(c, np, p);
      if (deleted && deleted->GetComponent(c, 0) != 0) {
        ++sc.cracks;
        for (int e = 0; e < 3; ++e) {
          const vtkIdType l[2] = {p[e], p[(e + 1) % 3]};
          marks->InsertNextCell(2, l);
        }
        continue;
      }
      polys->InsertNextCell(np, p);
      if (cf) append_value(values, value_of(cf, c), sc);
    }
    sc.marks->SetLines(marks);
  }
  sc.surface->SetPolys(polys);
  if (pf) {
    // point values over the points used by a drawn face
    std::vector<char> used(static_cast<std::size_t>(g->GetNumberOfPoints()), 0);
    polys->InitTraversal();
    vtkIdType np = 0;
    const vtkIdType* p = nullptr;
    while (polys->GetNextCell(np, p))
      for (vtkIdType e = 0; e < np; ++e) used[static_cast<std::size_t>(p[e])] = 1;
    for (vtkIdType q = 0; q < g->GetNumberOfPoints(); ++q) {
      const double v = value_of(pf, q);
      if (used[static_cast<std::size_t>(q)]) append_value(values, v, sc);
      else values->InsertNextValue(v);
    }
    sc.surface->GetPointData()->SetScalars(values);
    sc.point_scalars = true;
  } else if (cf) {
    sc.surface->GetCellData()->SetScalars(values);
    sc.point_scalars = false;
  }
  return sc;
}

/// The tool's surface: the zero level set of its signed distance at time t, sampled on a grid over
/// the sheet's bounds (plus a margin of 12 % of its size), first coarsely to find where the tool
/// is, then finely (about 120 cells across the tool's box) there.
vtkSmartPointer<vtkPolyData> tool_surface(const contact::Tool& tool, double t, const double bounds[6]) {
  const double L = std::max({bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4], 1e-12});
  const double m = 0.12 * L;
  std::array<double, 6> box{bounds[0] - m, bounds[1] + m, bounds[2] - m, bounds[3] + m, bounds[4] - m, bounds[5] + m};
  const Eigen::Vector3d p = tool.position(t);
  auto phi = [&](double x, double y, double z) {
    const double v = tool.eval_at(Eigen::Vector3d(x, y, z), p).phi;
    return std::isfinite(v) ? std::clamp(v, -1e30, 1e30) : 1e30;
  };
  // coarse pass: the cells within a cell diagonal of the tool
  const int nc = 96;
  const double s = std::max({box[1] - box[0], box[3] - box[2], box[5] - box[4]}) / nc;
  std::array<int, 3> n{};
  for (int a = 0; a < 3; ++a) n[static_cast<std::size_t>(a)] = std::max(2, static_cast<int>(std::ceil((box[2 * a + 1] - box[2 * a]) / s)) + 1);
  std::array<double, 6> in{1e300, -1e300, 1e300, -1e300, 1e300, -1e300};
  bool any = false;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const double x = box[0] + i * s, y = box[2] + j * s, z = box[4] + k * s;
        if (phi(x, y, z) > 1.8 * s) continue;
        any = true;
        in = {std::min(in[0], x), std::max(in[1], x), std::min(in[2], y), std::max(in[3], y), std::min(in[4], z), std::max(in[5], z)};
      }
  if (!any) return nullptr;
  for (int a = 0; a < 3; ++a) {
    in[2 * static_cast<std::size_t>(a)] = std::max(box[2 * static_cast<std::size_t>(a)], in[2 * static_cast<std::size_t>(a)] - 2 * s);
    in[2 * static_cast<std::size_t>(a) + 1] = std::min(box[2 * static_cast<std::size_t>(a) + 1], in[2 * static_cast<std::size_t>(a) + 1] + 2 * s);
  }
  // fine pass
  const double ext = std::max({in[1] - in[0], in[3] - in[2], in[5] - in[4]});
  double f = ext / 120;
  auto count = [&](double step) {
    double c = 1;
    for (int a = 0; a < 3; ++a) c *= std::ceil((in[2 * static_cast<std::size_t>(a) + 1] - in[2 * static_cast<std::size_t>(a)]) / step) + 1;
    return c;
  };
  while (count(f) > 4e6) f *= 1.25;
  for (int a = 0; a < 3; ++a)
    n[static_cast<std::size_t>(a)] = std::max(2, static_cast<int>(std::ceil((in[2 * static_cast<std::size_t>(a) + 1] - in[2 * static_cast<std::size_t>(a)]) / f)) + 1);
  vtkNew<vtkImageData> img;
  img->SetDimensions(n[0], n[1], n[2]);
  img->SetOrigin(in[0], in[2], in[4]);
  img->SetSpacing(f, f, f);
  vtkNew<vtkDoubleArray> v;
  v->SetName("phi");
  v->SetNumberOfValues(static_cast<vtkIdType>(n[0]) * n[1] * n[2]);
  vtkIdType q = 0;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) v->SetValue(q++, phi(in[0] + i * f, in[2] + j * f, in[4] + k * f));
  img->GetPointData()->SetScalars(v);
  vtkNew<vtkFlyingEdges3D> fe;
  fe->SetInputData(img);
  fe->SetValue(0, 0.0);
  fe->ComputeNormalsOff();  // flat normals from the triangles (the gradient normals shaded a thin blade black)
  fe->ComputeScalarsOff();
  fe->Update();
  vtkSmartPointer<vtkPolyData> out = fe->GetOutput();
  return out->GetNumberOfPoints() > 0 ? out : nullptr;
}

/// A square of the plane z = zs under the sheet (the substrate).
vtkSmartPointer<vtkPolyData> substrate_plane(double zs, const double b[6]) {
  const double mx = 0.08 * (b[1] - b[0]), my = 0.08 * (b[3] - b[2]);
  vtkNew<vtkPoints> p;
  p->InsertNextPoint(b[0] - mx, b[2] - my, zs);
  p->InsertNextPoint(b[1] + mx, b[2] - my, zs);
  p->InsertNextPoint(b[1] + mx, b[3] + my, zs);
  p->InsertNextPoint(b[0] - mx, b[3] + my, zs);
  vtkNew<vtkCellArray> c;
  const vtkIdType q[4] = {0, 1, 2, 3};
  c->InsertNextCell(4, q);
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(p);
  pd->SetPolys(c);
  return pd;
}

struct ColourScale {
  bool log = false;
  double lo = 0, hi = 1;
};

ColourScale colour_scale(const RenderOptions& o, const std::string& field, const Scene& sc,
                         const std::optional<std::array<double, 2>>& range) {
  ColourScale cs;
  cs.log = o.scale == "log" || (o.scale == "auto" && field.find("energy") != std::string::npos);
  if (range) {  // (--scale log with HI <= 0 is refused by cmd_render; auto is linear there)
    cs.lo = (*range)[0];
    cs.hi = (*range)[1];
    if (cs.hi <= 0) cs.log = false;
    if (cs.log && cs.lo <= 0) cs.lo = cs.hi * 1e-4;
    return cs;
  }
  if (cs.log) {
    if (sc.has_scalars && sc.hi > 0) {  // four decades below the maximum
      cs.hi = sc.hi;
      cs.lo = sc.hi * 1e-4;
      return cs;
    }
    cs.log = false;  // nothing positive to put on a log scale
  }
  if (sc.has_scalars) {
    cs.lo = sc.lo;
    cs.hi = sc.hi > sc.lo ? sc.hi : sc.lo + (std::abs(sc.lo) > 0 ? 1e-6 * std::abs(sc.lo) : 1.0);
  }
  return cs;
}

std::string pretty(const std::string& name) {
  std::string s = name;
  std::replace(s.begin(), s.end(), '_', ' ');
  return s;
}

/// Draws one frame and returns the PNG bytes.
std::string draw(const RenderOptions& o, const RunContext& rc, std::size_t k, Scene& sc, const ColourScale& cs,
                 const Size& size) {
  vtkNew<vtkRenderer> ren;
  ren->SetBackground(1, 1, 1);
  double b[6];
  sc.surface->GetBounds(b);

  // ParaView's "Cool to Warm" (Moreland's diverging map between these two colours), sampled into
  // a table of 256 colours that is linear in the value or in its logarithm (the colour bar then
  // labels a log scale as one)
  vtkNew<vtkColorTransferFunction> ctf;
  ctf->SetColorSpaceToDiverging();
  ctf->AddRGBPoint(0.0, 0.231373, 0.298039, 0.752941);
  ctf->AddRGBPoint(1.0, 0.705882, 0.0156863, 0.14902);
  vtkNew<vtkLookupTable> lut;
  lut->SetNumberOfTableValues(256);
  lut->SetRange(cs.lo, cs.hi);
  if (cs.log) lut->SetScaleToLog10();
  for (int i = 0; i < 256; ++i) {
    double rgb[3];
    ctf->GetColor(i / 255.0, rgb);
    lut->SetTableValue(i, rgb[0], rgb[1], rgb[2], 1.0);
  }
  if (sc.has_scalars) {
    // clamp to the range (a log scale cannot place values <= 0)
    vtkDataArray* v = sc.point_scalars ? sc.surface->GetPointData()->GetScalars() : sc.surface->GetCellData()->GetScalars();
    for (vtkIdType q = 0; q < v->GetNumberOfTuples(); ++q) {
      const double x = v->GetComponent(q, 0);
      v->SetComponent(q, 0, std::isfinite(x) ? std::clamp(x, cs.lo, cs.hi) : cs.lo);
    }
  }

  vtkNew<vtkPolyDataMapper> sm;
  sm->SetInputData(sc.surface);
  if (sc.has_scalars) {
    sm->SetLookupTable(lut);
    sm->UseLookupTableScalarRangeOn();
    sm->SetScalarModeToDefault();
    sm->ScalarVisibilityOn();
  } else {
    sm->ScalarVisibilityOff();
  }
  vtkNew<vtkActor> sa;
  sa->SetMapper(sm);
  sa->GetProperty()->SetColor(0.75, 0.78, 0.85);
  sa->GetProperty()->SetAmbient(0.2);
  sa->GetProperty()->SetDiffuse(0.85);
  sa->GetProperty()->SetSpecular(0.15);
  sa->GetProperty()->SetSpecularPower(20);
  ren->AddActor(sa);

  const int marker = std::max(2, size.h / 300);
  vtkNew<vtkPolyDataMapper> mm;
  mm->SetInputData(sc.marks);
  mm->ScalarVisibilityOff();
  vtkNew<vtkActor> ma;
  ma->SetMapper(mm);
  ma->GetProperty()->SetColor(0.05, 0.05, 0.05);
  ma->GetProperty()->SetPointSize(static_cast<float>(marker));
  ma->GetProperty()->SetLineWidth(static_cast<float>(std::max(1, marker / 2)));
  ma->GetProperty()->LightingOff();
  if (sc.marks->GetNumberOfCells() > 0) ren->AddActor(ma);

  const double t = rc.entries[k].time;
  const bool shell_problem = rc.scenario && rc.scenario->shell.enabled;
  vtkNew<vtkPolyDataMapper> tm;
  vtkNew<vtkActor> ta;
  if (rc.tool && !shell_problem) {
    sc.tool = tool_surface(*rc.tool, t, b);
    if (sc.tool) {
      tm->SetInputData(sc.tool);
      tm->ScalarVisibilityOff();
      ta->SetMapper(tm);
      ta->GetProperty()->SetColor(0.62, 0.64, 0.68);
      ta->GetProperty()->SetAmbient(0.35);  // a face seen at a grazing angle of the headlight stays grey
      ta->GetProperty()->SetDiffuse(0.7);
      ta->GetProperty()->SetSpecular(0.4);
      ta->GetProperty()->SetSpecularPower(30);
      ren->AddActor(ta);
    }
  }
  vtkNew<vtkPolyDataMapper> bm;
  vtkNew<vtkActor> ba;
  if (rc.scenario && rc.scenario->substrate.enabled) {
    sc.substrate = substrate_plane(rc.scenario->substrate.height - 0.02 * (b[3] - b[2]), b);
    bm->SetInputData(sc.substrate);
    ba->SetMapper(bm);
    ba->GetProperty()->SetColor(0.55, 0.55, 0.55);
    ba->GetProperty()->SetOpacity(0.35);
    ren->AddActor(ba);
  }

  // camera: the scene's centre, direction by view, fitted to sheet and tool
  double all[6];
  std::copy(b, b + 6, all);
  if (sc.tool) {
    double tb[6];
    sc.tool->GetBounds(tb);
    for (int a = 0; a < 3; ++a) {
      all[2 * a] = std::min(all[2 * a], tb[2 * a]);
      all[2 * a + 1] = std::max(all[2 * a + 1], tb[2 * a + 1]);
    }
  }
  const double c[3] = {0.5 * (all[0] + all[1]), 0.5 * (all[2] + all[3]), 0.5 * (all[4] + all[5])};
  double d[3] = {0.5, -1.0, 0.8}, up[3] = {0, 0, 1};
  // auto: from under the sheet for a cone (driven down through it: the petals hang below), else iso
  const std::string view =
      o.view != "auto" ? o.view : (rc.scenario && rc.scenario->tool.shape == "cone" ? "below" : "iso");
  if (view == "top") {
    d[0] = 0, d[1] = 0, d[2] = 1;
    up[0] = 0, up[1] = 1, up[2] = 0;
  } else if (view == "side") {
    d[0] = 0, d[1] = -1, d[2] = 0;
  } else if (view == "below") {
    d[2] = -0.8;
  }
  const double dn = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  vtkCamera* cam = ren->GetActiveCamera();
  cam->SetFocalPoint(c);
  cam->SetPosition(c[0] + d[0] / dn, c[1] + d[1] / dn, c[2] + d[2] / dn);
  cam->SetViewUp(up);
  ren->ResetCamera(all);
  cam->Zoom(1.3);
  ren->ResetCameraClippingRange();

  // colour bar
  vtkNew<vtkScalarBarActor> bar;
  if (sc.has_scalars) {
    bar->SetLookupTable(lut);
    bar->SetNumberOfLabels(5);
    bar->SetLabelFormat(cs.log ? "%.1e" : "%-#6.3g");
    bar->SetOrientationToVertical();
    bar->SetPosition(0.87, 0.10);
    bar->SetWidth(0.10);
    bar->SetHeight(0.74);
    bar->SetBarRatio(0.3);
    bar->UnconstrainedFontSizeOn();
    for (vtkTextProperty* tp : {bar->GetTitleTextProperty(), bar->GetLabelTextProperty()}) {
      tp->SetColor(0.1, 0.1, 0.1);
      tp->SetFontSize(std::max(10, size.h / 48));
      tp->ShadowOff();
      tp->BoldOff();
      tp->ItalicOff();
    }
    ren->AddActor2D(bar);
  }
  // the bar's title, right-aligned in the upper-right corner (a title centred over the bar would
  // run off a narrow image)
  vtkNew<vtkTextActor> bar_title;
  if (sc.has_scalars) {
    bar_title->SetInput((pretty(rc.field) + (cs.log ? "\n(log scale)" : "")).c_str());
    vtkTextProperty* tp = bar_title->GetTextProperty();
    tp->SetColor(0.1, 0.1, 0.1);
    tp->SetFontSize(std::max(10, size.h / 42));
    tp->SetJustificationToRight();
    tp->SetVerticalJustificationToTop();
    bar_title->SetDisplayPosition(size.w - size.h / 50 - 4, size.h - size.h / 50 - 4);
    ren->AddActor2D(bar_title);
  }

  // text
  std::string head = rc.name;
  head += fmt::format("   ({})", sc.solver);
  std::string line;
  if (shell_problem) {
    line = fmt::format("load factor {:.4g}", t);
  } else {
    const bool si = rc.scenario && rc.scenario->si_units;
    line = fmt::format("t = {:.5g} {}", t, si ? "s" : "h/c");
    if (rc.tool) line += fmt::format("   tool travel {:.4g} {}", rc.tool->travelled(t), si ? "m" : "h");
  }
  line += fmt::format("   frame {}/{}   {} {}", k, rc.entries.size() - 1, sc.cracks, sc.crack_word);
  vtkNew<vtkTextActor> text;
  text->SetInput((head + "\n" + line).c_str());
  text->GetTextProperty()->SetColor(0.05, 0.05, 0.05);
  text->GetTextProperty()->SetFontSize(std::max(11, size.h / 36));
  text->GetTextProperty()->SetBackgroundColor(1, 1, 1);  // readable over the sheet
  text->GetTextProperty()->SetBackgroundOpacity(0.6);
  text->GetTextProperty()->SetJustificationToLeft();
  text->GetTextProperty()->SetVerticalJustificationToTop();
  text->SetDisplayPosition(size.h / 50 + 4, size.h - size.h / 50 - 4);
  ren->AddActor2D(text);

  vtkNew<vtkRenderWindow> win;
  win->SetOffScreenRendering(1);
  win->SetSize(size.w, size.h);
  win->SetMultiSamples(4);
  win->AddRenderer(ren);
  win->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(win);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkNew<vtkPNGWriter> png;
  png->SetInputConnection(grab->GetOutputPort());
  png->WriteToMemoryOn();
  png->Write();
  vtkUnsignedCharArray* bytes = png->GetResult();
  if (!bytes || bytes->GetNumberOfTuples() == 0) throw std::runtime_error("the PNG encoder wrote nothing");
  return std::string(reinterpret_cast<const char*>(bytes->GetPointer(0)),
                     static_cast<std::size_t>(bytes->GetNumberOfTuples() * bytes->GetNumberOfComponents()));
}

/// The stem of the scenario file named on the "# source: FILE" line of scenario.resolved.toml.
std::string scenario_name(const fs::path& resolved) {
  std::ifstream in(resolved);
  std::string line;
  for (int k = 0; k < 8 && std::getline(in, line); ++k)
    if (line.rfind("# source: ", 0) == 0) return fs::path(line.substr(10)).stem().string();
  return {};
}

/// Runs `tearlab render ...` again under xvfb-run when there is no display. Returns only when
/// it does not re-execute (a display is there, or this process already runs under Xvfb).
void ensure_display(const Size& size, char** argv) {
  const char* disp = std::getenv("DISPLAY");
  if ((disp && *disp) || std::getenv(kUnderXvfb)) return;
  if (on_path("xvfb-run").empty() || on_path("xauth").empty())
    throw io::SpecError("DISPLAY", 0, "",
                        "no X display and no xvfb-run (with xauth) to make one: install the packages xvfb and xauth "
                        "(scripts/install_deps.sh) or set DISPLAY");
  const std::string exe = self_executable(argv[0]).string();
  // -noreset: the server stays up between the renderer's connections; -n: the search for a free
  // display starts at a number of this process (two xvfb-run -a started together can pick the
  // same one)
  const std::string screen =
      fmt::format("-screen 0 {}x{}x24 -nolisten tcp -noreset", std::max(size.w, 1920), std::max(size.h, 1080));
  const std::string first = std::to_string(100 + ::getpid() % 800);
  std::vector<std::string> args = {"xvfb-run", "-a", "-n", first, "-s", screen, exe};
  for (int i = 1; argv[i]; ++i) args.emplace_back(argv[i]);
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  ::setenv(kUnderXvfb, "1", 1);
  std::fflush(stdout);
  std::fflush(stderr);
  ::execvp("xvfb-run", cargs.data());
  throw std::runtime_error(std::string("cannot run xvfb-run: ") + std::strerror(errno));
}

}  // namespace

CLI::App* add_render_command(CLI::App& app, RenderOptions& o) {
  CLI::App* c = app.add_subcommand("render", "draw frames of a run (lattice or FEM) as PNG images, without a display");
  c->add_option("outdir", o.outdir, "output directory of the run (holds series.pvd)")->required();
  c->add_option("--frame,-f", o.frame, "last (default), all, or N: the N-th frame of series.pvd, from 0");
  c->add_option("--field", o.field, "array to colour by (default stretching_energy_density)");
  c->add_option("--view", o.view,
                 "auto (default: below for a cone, else iso), iso, top, side or below (iso from under the sheet)")
      ->check(CLI::IsMember({"auto", "iso", "top", "side", "below"}));
  c->add_option("--output,-o", o.output, "PNG file (one frame) or directory (--frame all); default OUTDIR/render/");
  c->add_option("--size", o.size, "image size WIDTHxHEIGHT in pixels (default 1280x720)");
  c->add_option("--scale", o.scale, "colour scale: auto (log for energies), log or linear")
      ->check(CLI::IsMember({"auto", "log", "linear"}));
  c->add_option("--range", o.range, "colour range LO:HI (default: from the frame; the last frame for a sequence)");
  c->add_flag("--quiet,-q", o.quiet, "print nothing but errors");
  return c;
}

int cmd_render(const RenderOptions& o, char** argv) {
  const Size size = parse_size(o.size);
  const auto range = parse_range(o.range);
  if (range && (*range)[1] <= 0 && o.scale == "log")
    throw io::SpecError("--range", 0, "", fmt::format("'{}': a log scale needs HI > 0", o.range));
  RunContext rc;
  rc.outdir = fs::path(o.outdir);
  rc.quiet = o.quiet;
  std::error_code ec;
  if (!fs::is_directory(rc.outdir, ec)) throw io::SpecError(o.outdir, 0, "", "no such run directory");
  const fs::path pvd = rc.outdir / "series.pvd";
  if (!fs::is_regular_file(pvd, ec))
    throw io::SpecError(pvd.string(), 0, "", "not found: the run has written no frame series (output.frame_interval)");
  try {
    rc.entries = io::read_pvd(pvd);
  } catch (const std::exception& e) {
    throw io::SpecError(pvd.string(), 0, "", e.what());
  }
  if (rc.entries.empty()) throw io::SpecError(pvd.string(), 0, "", "lists no frame yet");

  // which frames
  std::vector<std::size_t> frames;
  if (o.frame == "last") {
    frames.push_back(rc.entries.size() - 1);
  } else if (o.frame == "all") {
    for (std::size_t k = 0; k < rc.entries.size(); ++k) frames.push_back(k);
  } else {
    char* end = nullptr;
    const long n = std::strtol(o.frame.c_str(), &end, 10);
    if (o.frame.empty() || *end || n < 0 || static_cast<std::size_t>(n) >= rc.entries.size())
      throw io::SpecError("--frame", 0, "",
                          fmt::format("'{}' is not last, all or a frame number 0..{} of {}", o.frame,
                                      rc.entries.size() - 1, pvd.string()));
    frames.push_back(static_cast<std::size_t>(n));
  }

  // outputs
  const bool sequence = frames.size() > 1 || o.frame == "all";
  fs::path out_dir;
  fs::path single;
  if (sequence) {
    out_dir = o.output.empty() ? rc.outdir / "render" : fs::path(o.output);
    if (out_dir.extension() == ".png")
      throw io::SpecError("--output", 0, "", "--frame all writes a directory of images: give a directory, not a .png");
  } else {
    single = o.output.empty() ? rc.outdir / "render" / (fs::path(rc.entries[frames[0]].file).stem().string() + ".png")
                              : fs::path(o.output);
    if (single.extension() != ".png") throw io::SpecError("--output", 0, "", fmt::format("'{}' is not a .png file", single.string()));
    out_dir = single.parent_path().empty() ? fs::path(".") : single.parent_path();
  }
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir, ec))
    throw io::SpecError(out_dir.string(), 0, "--output", "cannot create the directory: " + ec.message());

  // the scenario (tool, substrate, name); a run directory without it is drawn without the tool
  const fs::path resolved = rc.outdir / "scenario.resolved.toml";
  if (fs::is_regular_file(resolved, ec)) {
    try {
      rc.scenario = io::load_scenario(resolved.string());
      if (!rc.scenario->shell.enabled && !rc.scenario->tool.shape.empty()) rc.tool = contact::scenario_tool(*rc.scenario);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "tearlab: warning: render: %s: %s; drawing without the tool\n", resolved.c_str(), e.what());
      rc.scenario.reset();
      rc.tool.reset();
    }
  }
  rc.name = scenario_name(resolved);
  if (rc.name.empty()) rc.name = fs::absolute(rc.outdir).lexically_normal().filename().string();
  rc.field = o.field.empty() ? kDefaultField : o.field;
  rc.field_explicit = !o.field.empty();

  // the options, the series and the scenario are checked; the frames (and --field) are read
  // below, under the display
  ensure_display(size, argv);

  const auto t0 = std::chrono::steady_clock::now();
  // the last frame first: a run that did not write the default field is coloured by the
  // displacement where written (decided before any colour range is taken), and a sequence takes
  // its colour range from it
  std::optional<Scene> last = build_scene(rc, frames.back());
  if (!last->has_scalars && !rc.field_explicit && rc.field == kDefaultField) {
    rc.field = "displacement";
    last = build_scene(rc, frames.back());
  }
  std::optional<ColourScale> fixed;
  if (sequence && !range) fixed = colour_scale(o, rc.field, *last, range);
  std::vector<fs::path> written;
  for (std::size_t k : frames) {
    const auto f0 = std::chrono::steady_clock::now();
    Scene sc = k == frames.back() && last ? std::move(*last) : build_scene(rc, k);
    if (k == frames.back()) last.reset();
    const ColourScale cs = fixed ? *fixed : colour_scale(o, rc.field, sc, range);
    const std::string png = draw(o, rc, k, sc, cs, size);
    const fs::path file = sequence ? out_dir / (fs::path(rc.entries[k].file).stem().string() + ".png") : single;
    io::atomic_write_file(file, png);
    written.push_back(file);
    if (!o.quiet)
      std::printf("render: frame %zu (t = %.6g) -> %s (%.2f s)\n", k, rc.entries[k].time, file.c_str(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - f0).count());
  }
  if (sequence && written.size() > 1) {
    if (const fs::path ffmpeg = on_path("ffmpeg"); !ffmpeg.empty()) {
      // frames listed in order: a concat list keeps the series' own numbering
      const fs::path list = out_dir / "frames.txt";
      std::string text;
      // (ffmpeg's concat list quotes with '...'; a ' in a path is written '\'' )
      auto quoted = [](const fs::path& f) {
        std::string s;
        for (char c : fs::absolute(f).string()) s += c == '\'' ? std::string("'\\''") : std::string(1, c);
        return "'" + s + "'";
      };
      for (const auto& f : written) text += fmt::format("file {}\nduration 0.1\n", quoted(f));
      text += fmt::format("file {}\n", quoted(written.back()));
      io::atomic_write_file(list, text);
      ChildJob job;
      const fs::path movie = out_dir / "series.mp4";
      job.argv = {ffmpeg.string(), "-y", "-loglevel", "error", "-f", "concat", "-safe", "0", "-i", list.string(),
                  "-vf", "scale=trunc(iw/2)*2:trunc(ih/2)*2", "-pix_fmt", "yuv420p", "-c:v", "libx264",
                  (out_dir / ".series.tmp.mp4").string()};
      job.log = out_dir / "ffmpeg.log";
      std::vector<ChildJob> jobs{job};
      run_children(jobs, 1);
      if (jobs[0].exit_code == 0 && (fs::rename(out_dir / ".series.tmp.mp4", movie, ec), !ec)) {
        fs::remove(jobs[0].log, ec);
        if (!o.quiet) std::printf("render: movie -> %s\n", movie.c_str());
      } else {
        fs::remove(out_dir / ".series.tmp.mp4", ec);
        std::fprintf(stderr, "tearlab: warning: render: ffmpeg failed (%s); the frames are written\n",
                     last_error_line(jobs[0].log).c_str());
      }
      fs::remove(list, ec);
    } else if (!o.quiet) {
      std::printf("render: no movie (ffmpeg is not installed: apt-get install ffmpeg)\n");
    }
  }
  if (!o.quiet && written.size() > 1)
    std::printf("render: %zu frames in %.1f s\n", written.size(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

}  // namespace tearlab::app
