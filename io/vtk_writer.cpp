#include "io/vtk_writer.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include "io/json_summary.hpp"

namespace tearlab::io {

namespace fs = std::filesystem;

// ------------------------------------------------------------------ Frame: building and checks
namespace {

constexpr const char* kTimeValue = "TimeValue";

[[noreturn]] void invalid(const std::string& msg) { throw std::invalid_argument("tearlab::io::Frame: " + msg); }

void check_field(const Field& f, std::size_t count, const char* where) {
  if (f.name.empty()) invalid(fmt::format("{} field with an empty name", where));
  if (f.components < 1)
    invalid(fmt::format("{} field '{}' has {} components (must be >= 1)", where, f.name, f.components));
  const std::size_t expected = static_cast<std::size_t>(f.components) * count;
  if (f.values.size() != expected)
    invalid(fmt::format("{} field '{}' has {} values, expected {} components x {} {}s = {}", where, f.name,
                        f.values.size(), f.components, count, where, expected));
  if (f.is_integer) {
    for (std::size_t i = 0; i < f.values.size(); ++i) {
      const double v = f.values[i];
      if (!(v == std::floor(v)) || v < static_cast<double>(INT_MIN) || v > static_cast<double>(INT_MAX))
        invalid(fmt::format("integer {} field '{}' has the non-integer or out-of-range value {} at index {}",
                            where, f.name, v, i));
    }
  }
}

void check_unique(const std::vector<Field>& fields, const std::string& name, const char* where) {
  for (const auto& f : fields)
    if (f.name == name) invalid(fmt::format("{} field '{}' added twice", where, name));
}

/// Number of points a cell type requires: > 0 exact, < 0 means "at least -n", 0 unknown type.
int required_points(int type) {
  switch (type) {
    case vtk_cell::vertex: return 1;
    case vtk_cell::poly_vertex: return -1;
    case vtk_cell::line: return 2;
    case vtk_cell::poly_line: return -2;
    case vtk_cell::triangle: return 3;
    case vtk_cell::quad: return 4;
    default: return 0;
  }
}

Field make_field(const std::string& name, const Eigen::Ref<const Eigen::MatrixXd>& v) {
  Field f;
  f.name = name;
  f.components = static_cast<int>(v.rows());
  f.values.resize(static_cast<std::size_t>(v.size()));
  // Ref<const MatrixXd> has unit inner stride: copy column by column (tuple-major).
  for (Eigen::Index c = 0; c < v.cols(); ++c)
    for (Eigen::Index r = 0; r < v.rows(); ++r)
      f.values[static_cast<std::size_t>(c * v.rows() + r)] = v(r, c);
  return f;
}

Field make_int_field(const std::string& name, const std::vector<int>& v) {
  Field f;
  f.name = name;
  f.components = 1;
  f.values.assign(v.begin(), v.end());
  f.is_integer = true;
  return f;
}

}  // namespace

Frame& Frame::add_cell(int type, std::initializer_list<int64_t> point_ids) {
  if (cell_offsets.empty()) cell_offsets.push_back(0);
  cell_types.push_back(type);
  connectivity.insert(connectivity.end(), point_ids.begin(), point_ids.end());
  cell_offsets.push_back(static_cast<int64_t>(connectivity.size()));
  return *this;
}

Frame& Frame::add_point_field(Field f) {
  check_field(f, point_count(), "point");
  check_unique(point_fields, f.name, "point");
  point_fields.push_back(std::move(f));
  return *this;
}

Frame& Frame::add_cell_field(Field f) {
  check_field(f, cell_count(), "cell");
  check_unique(cell_fields, f.name, "cell");
  cell_fields.push_back(std::move(f));
  return *this;
}

Frame& Frame::add_point_scalar(const std::string& name, const Eigen::Ref<const Eigen::VectorXd>& v) {
  return add_point_field(make_field(name, v.transpose()));
}
Frame& Frame::add_cell_scalar(const std::string& name, const Eigen::Ref<const Eigen::VectorXd>& v) {
  return add_cell_field(make_field(name, v.transpose()));
}
Frame& Frame::add_point_vector(const std::string& name, const Eigen::Ref<const Eigen::MatrixXd>& v) {
  return add_point_field(make_field(name, v));
}
Frame& Frame::add_cell_vector(const std::string& name, const Eigen::Ref<const Eigen::MatrixXd>& v) {
  return add_cell_field(make_field(name, v));
}
Frame& Frame::add_point_int(const std::string& name, const std::vector<int>& v) {
  return add_point_field(make_int_field(name, v));
}
Frame& Frame::add_cell_int(const std::string& name, const std::vector<int>& v) {
  return add_cell_field(make_int_field(name, v));
}

Frame& Frame::add_string(const std::string& key, const std::string& value) {
  if (key.empty()) invalid("field-data string with an empty key");
  if (key == kTimeValue) invalid("field-data key 'TimeValue' is reserved for the frame time");
  for (const auto& kv : field_data_strings)
    if (kv.first == key) invalid(fmt::format("field-data string '{}' added twice", key));
  field_data_strings.emplace_back(key, value);
  return *this;
}

void Frame::validate() const {
  const std::size_t n = point_count();
  const std::size_t m = cell_count();
  if (!points.allFinite()) invalid("points contain NaN or inf");
  if (!std::isfinite(time)) invalid("time is not finite");

  if (m == 0) {
    if (!(cell_offsets.empty() || (cell_offsets.size() == 1 && cell_offsets[0] == 0)))
      invalid("cell_offsets must be empty or {0} when there are no cells");
    if (!connectivity.empty()) invalid("connectivity given but there are no cells");
  } else {
    if (cell_offsets.size() != m + 1)
      invalid(fmt::format("cell_offsets has {} entries, expected cells + 1 = {}", cell_offsets.size(), m + 1));
    if (cell_offsets.front() != 0) invalid("cell_offsets[0] must be 0");
    if (cell_offsets.back() != static_cast<int64_t>(connectivity.size()))
      invalid(fmt::format("cell_offsets[{}] = {} but connectivity has {} entries", m, cell_offsets.back(),
                          connectivity.size()));
    for (std::size_t c = 0; c < m; ++c) {
      const int64_t len = cell_offsets[c + 1] - cell_offsets[c];
      if (len < 0) invalid(fmt::format("cell_offsets decrease at cell {}", c));
      const int req = required_points(cell_types[c]);
      if (req == 0) invalid(fmt::format("cell {} has unsupported VTK cell type {}", c, cell_types[c]));
      if ((req > 0 && len != req) || (req < 0 && len < -req))
        invalid(fmt::format("cell {} of VTK type {} has {} points", c, cell_types[c], len));
    }
    for (std::size_t i = 0; i < connectivity.size(); ++i)
      if (connectivity[i] < 0 || connectivity[i] >= static_cast<int64_t>(n))
        invalid(fmt::format("connectivity[{}] = {} is outside [0, {})", i, connectivity[i], n));
  }

  std::set<std::string> names;
  for (const auto& f : point_fields) {
    check_field(f, n, "point");
    if (!names.insert(f.name).second) invalid(fmt::format("point field '{}' appears twice", f.name));
  }
  names.clear();
  for (const auto& f : cell_fields) {
    check_field(f, m, "cell");
    if (!names.insert(f.name).second) invalid(fmt::format("cell field '{}' appears twice", f.name));
  }
  names.clear();
  for (const auto& kv : field_data_strings) {
    if (kv.first.empty()) invalid("field-data string with an empty key");
    if (kv.first == kTimeValue) invalid("field-data key 'TimeValue' is reserved for the frame time");
    if (!names.insert(kv.first).second) invalid(fmt::format("field-data string '{}' appears twice", kv.first));
  }
}

Frame points_as_vertices(const Eigen::Ref<const Eigen::Matrix3Xd>& X) {
  Frame f;
  f.points = X;
  const std::size_t n = static_cast<std::size_t>(X.cols());
  f.cell_types.assign(n, vtk_cell::vertex);
  f.cell_offsets.resize(n + 1);
  f.connectivity.resize(n);
  for (std::size_t i = 0; i <= n; ++i) f.cell_offsets[i] = static_cast<int64_t>(i);
  for (std::size_t i = 0; i < n; ++i) f.connectivity[i] = static_cast<int64_t>(i);
  return f;
}

Frame points_and_lines(const Eigen::Ref<const Eigen::Matrix3Xd>& X, const Eigen::Ref<const Eigen::Matrix2Xi>& bonds) {
  Frame f;
  f.points = X;
  const std::size_t m = static_cast<std::size_t>(bonds.cols());
  f.cell_types.assign(m, vtk_cell::line);
  f.cell_offsets.resize(m + 1);
  f.connectivity.resize(2 * m);
  for (std::size_t b = 0; b <= m; ++b) f.cell_offsets[b] = static_cast<int64_t>(2 * b);
  for (std::size_t b = 0; b < m; ++b) {
    f.connectivity[2 * b] = bonds(0, static_cast<Eigen::Index>(b));
    f.connectivity[2 * b + 1] = bonds(1, static_cast<Eigen::Index>(b));
  }
  return f;
}

Frame triangles(const Eigen::Ref<const Eigen::Matrix3Xd>& V, const Eigen::Ref<const Eigen::Matrix3Xi>& F) {
  Frame f;
  f.points = V;
  const std::size_t m = static_cast<std::size_t>(F.cols());
  f.cell_types.assign(m, vtk_cell::triangle);
  f.cell_offsets.resize(m + 1);
  f.connectivity.resize(3 * m);
  for (std::size_t t = 0; t <= m; ++t) f.cell_offsets[t] = static_cast<int64_t>(3 * t);
  for (std::size_t t = 0; t < m; ++t)
    for (int k = 0; k < 3; ++k) f.connectivity[3 * t + static_cast<std::size_t>(k)] = F(k, static_cast<Eigen::Index>(t));
  return f;
}

// ------------------------------------------------------------------ .vtu writing
namespace {

vtkSmartPointer<vtkDataArray> to_vtk_array(const Field& f) {
  const vtkIdType tuples = static_cast<vtkIdType>(f.values.size() / static_cast<std::size_t>(f.components));
  if (f.is_integer) {
    auto a = vtkSmartPointer<vtkIntArray>::New();
    a->SetName(f.name.c_str());
    a->SetNumberOfComponents(f.components);
    a->SetNumberOfTuples(tuples);
    int* dst = a->GetPointer(0);
    for (std::size_t i = 0; i < f.values.size(); ++i) dst[i] = static_cast<int>(f.values[i]);
    return a;
  }
  // the frame's values themselves, not a copy (save = 1: VTK does not free them); the frame
  // outlives the grid built from it
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(f.name.c_str());
  a->SetNumberOfComponents(f.components);
  if (!f.values.empty()) a->SetArray(const_cast<double*>(f.values.data()), static_cast<vtkIdType>(f.values.size()), 1);
  return a;
}

/// The unstructured grid of a validated frame, for vtkXMLUnstructuredGridWriter. The points, the
/// double fields and (where vtkIdType is 64-bit, as the frame's) the cell arrays are the frame's
/// own arrays, not copies: `frame` must outlive the grid.
vtkSmartPointer<vtkUnstructuredGrid> vtu_grid(const Frame& frame) {
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();

  const vtkIdType n = static_cast<vtkIdType>(frame.point_count());
  vtkNew<vtkDoubleArray> coords;
  coords->SetNumberOfComponents(3);
  if (n > 0)
    coords->SetArray(const_cast<double*>(frame.points.data()), 3 * n, 1);
  else
    coords->SetNumberOfTuples(0);
  vtkNew<vtkPoints> points;
  points->SetData(coords);
  grid->SetPoints(points);

  const std::size_t m = frame.cell_count();
  vtkNew<vtkIdTypeArray> offsets;
  vtkNew<vtkIdTypeArray> conn;
  if constexpr (sizeof(vtkIdType) == sizeof(std::int64_t)) {
    if (m > 0) {
      offsets->SetArray(reinterpret_cast<vtkIdType*>(const_cast<std::int64_t*>(frame.cell_offsets.data())),
                        static_cast<vtkIdType>(m + 1), 1);
      conn->SetArray(reinterpret_cast<vtkIdType*>(const_cast<std::int64_t*>(frame.connectivity.data())),
                     static_cast<vtkIdType>(frame.connectivity.size()), 1);
    } else {
      offsets->SetNumberOfValues(1);
      offsets->SetValue(0, 0);
    }
  } else {
    offsets->SetNumberOfValues(static_cast<vtkIdType>(m + 1));
    conn->SetNumberOfValues(static_cast<vtkIdType>(frame.connectivity.size()));
    offsets->SetValue(0, 0);
    for (std::size_t c = 0; c < m; ++c)
      offsets->SetValue(static_cast<vtkIdType>(c + 1), static_cast<vtkIdType>(frame.cell_offsets[c + 1]));
    for (std::size_t i = 0; i < frame.connectivity.size(); ++i)
      conn->SetValue(static_cast<vtkIdType>(i), static_cast<vtkIdType>(frame.connectivity[i]));
  }
  vtkNew<vtkCellArray> cells;
  cells->SetData(offsets, conn);
  vtkNew<vtkUnsignedCharArray> types;
  types->SetNumberOfValues(static_cast<vtkIdType>(m));
  for (std::size_t c = 0; c < m; ++c)
    types->SetValue(static_cast<vtkIdType>(c), static_cast<unsigned char>(frame.cell_types[c]));
  grid->SetCells(types, cells);

  for (const auto& f : frame.point_fields) grid->GetPointData()->AddArray(to_vtk_array(f));
  for (const auto& f : frame.cell_fields) grid->GetCellData()->AddArray(to_vtk_array(f));

  vtkNew<vtkDoubleArray> time;
  time->SetName(kTimeValue);
  time->SetNumberOfTuples(1);
  time->SetValue(0, frame.time);
  grid->GetFieldData()->AddArray(time);
  for (const auto& kv : frame.field_data_strings) {
    vtkNew<vtkStringArray> s;
    s->SetName(kv.first.c_str());
    s->InsertNextValue(kv.second.c_str());
    grid->GetFieldData()->AddArray(s);
  }

  return grid;
}

void configure(vtkXMLUnstructuredGridWriter* writer) {
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  writer->SetHeaderTypeToUInt64();
}

}  // namespace

void write_vtu(const fs::path& path, const Frame& frame, bool sync) {
  frame.validate();
  const vtkSmartPointer<vtkUnstructuredGrid> grid = vtu_grid(frame);
  // written by VTK straight into the temporary file (compressed block by block), not assembled as
  // a string first: a frame of the 411 281-site lattice is ~40 MB on disk
  atomic_write_file_with(
      path,
      [&](const fs::path& tmp) {
        vtkNew<vtkXMLUnstructuredGridWriter> writer;
        writer->SetInputData(grid);
        configure(writer);
        writer->SetFileName(tmp.c_str());
        if (writer->Write() != 1 || writer->GetErrorCode() != 0)
          throw std::runtime_error(
              fmt::format("tearlab::io::write_vtu: vtkXMLUnstructuredGridWriter failed writing '{}'", path.string()));
      },
      sync);
}

// ------------------------------------------------------------------ .pvd index
namespace {

bool valid_series_name(const std::string& s) {
  if (s.empty() || s == "." || s == "..") return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
  });
}

/// Frame number of `filename` if it is `<name>_<digits>.vtu`, else -1.
long long frame_number(const std::string& filename, const std::string& name) {
  const std::string head = name + "_";
  const std::string tail = ".vtu";
  if (filename.size() <= head.size() + tail.size()) return -1;
  if (filename.compare(0, head.size(), head) != 0) return -1;
  if (filename.compare(filename.size() - tail.size(), tail.size(), tail) != 0) return -1;
  const std::string digits = filename.substr(head.size(), filename.size() - head.size() - tail.size());
  if (digits.size() > 18 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return -1;
  return std::stoll(digits);
}

std::string pvd_text(const std::vector<PvdEntry>& entries) {
  std::string s =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
      "  <Collection>\n";
  for (const auto& e : entries)
    s += fmt::format("    <DataSet timestep=\"{:.17g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", e.time, e.file);
  s += "  </Collection>\n</VTKFile>\n";
  return s;
}

/// Delete frames/<name>_<digits>.vtu files whose relative name is not in `keep`.
void remove_unlisted_frames(const fs::path& frames_dir, const std::string& name, const std::vector<PvdEntry>& keep) {
  std::set<std::string> listed;
  for (const auto& e : keep) listed.insert(fs::path(e.file).lexically_normal().generic_string());
  std::error_code ec;
  if (!fs::is_directory(frames_dir, ec)) return;
  std::vector<fs::path> doomed;
  for (const auto& entry : fs::directory_iterator(frames_dir, ec)) {
    const std::string fn = entry.path().filename().string();
    if (frame_number(fn, name) < 0) continue;
    if (listed.count((fs::path("frames") / fn).generic_string()) == 0) doomed.push_back(entry.path());
  }
  for (const auto& p : doomed) fs::remove(p, ec);
}

}  // namespace

std::vector<PvdEntry> read_pvd(const fs::path& pvd_path) {
  std::error_code ec;
  if (!fs::is_regular_file(pvd_path, ec))
    throw std::runtime_error(fmt::format("tearlab::io::read_pvd: '{}' does not exist or is not a file", pvd_path.string()));
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(pvd_path.c_str());
  if (parser->Parse() != 1 || parser->GetRootElement() == nullptr)
    throw std::runtime_error(fmt::format("tearlab::io::read_pvd: cannot parse '{}' as XML", pvd_path.string()));
  vtkXMLDataElement* root = parser->GetRootElement();
  const char* type = root->GetAttribute("type");
  if (std::string(root->GetName()) != "VTKFile" || type == nullptr || std::string(type) != "Collection")
    throw std::runtime_error(
        fmt::format("tearlab::io::read_pvd: '{}' is not a VTKFile of type Collection", pvd_path.string()));
  std::vector<PvdEntry> out;
  vtkXMLDataElement* coll = root->FindNestedElementWithName("Collection");
  if (coll == nullptr) return out;
  for (int i = 0; i < coll->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* ds = coll->GetNestedElement(i);
    if (std::string(ds->GetName()) != "DataSet") continue;
    const char* file = ds->GetAttribute("file");
    if (file == nullptr)
      throw std::runtime_error(fmt::format("tearlab::io::read_pvd: DataSet {} in '{}' has no file", i, pvd_path.string()));
    PvdEntry e;
    e.file = file;
    if (const char* ts = ds->GetAttribute("timestep")) {
      char* end = nullptr;
      e.time = std::strtod(ts, &end);
      if (end == ts)
        throw std::runtime_error(
            fmt::format("tearlab::io::read_pvd: bad timestep '{}' in '{}'", ts, pvd_path.string()));
    }
    out.push_back(std::move(e));
  }
  return out;
}

PvdSeries::PvdSeries(const fs::path& out_dir, std::string name, bool sync, int)
    : out_dir_(out_dir), name_(std::move(name)), sync_(sync) {
  if (!valid_series_name(name_))
    throw std::invalid_argument(fmt::format("tearlab::io::PvdSeries: bad series name '{}'", name_));
  std::error_code ec;
  fs::create_directories(frames_dir(), ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("tearlab::io::PvdSeries: cannot create '{}': {}", frames_dir().string(), ec.message()));
}

PvdSeries::PvdSeries(const fs::path& out_dir, std::string name, bool sync) : PvdSeries(out_dir, std::move(name), sync, 0) {
  remove_unlisted_frames(frames_dir(), name_, {});
  remove_atomic_temp_files(frames_dir(), name_ + "_");
  remove_atomic_temp_files(out_dir_, name_ + ".pvd");
  write_index();
}

PvdSeries PvdSeries::reopen(const fs::path& out_dir, std::string name, double keep_until_time, bool sync) {
  PvdSeries s(out_dir, std::move(name), sync, 0);
  std::error_code ec;
  if (!fs::exists(s.pvd_path(), ec)) return PvdSeries(out_dir, s.name_, sync);

  const std::vector<PvdEntry> listed = read_pvd(s.pvd_path());
  long long highest = -1;
  for (const auto& e : listed) {
    if (!(e.time <= keep_until_time)) continue;
    if (!fs::is_regular_file(out_dir / e.file, ec)) continue;
    s.entries_.push_back(e);
    highest = std::max(highest, frame_number(fs::path(e.file).filename().string(), s.name_));
  }
  s.next_index_ = highest >= 0 ? static_cast<std::size_t>(highest + 1) : s.entries_.size();
  remove_unlisted_frames(s.frames_dir(), s.name_, s.entries_);
  remove_atomic_temp_files(s.frames_dir(), s.name_ + "_");
  remove_atomic_temp_files(out_dir, s.name_ + ".pvd");
  if (s.entries_.size() != listed.size()) s.write_index();
  return s;
}

fs::path PvdSeries::pvd_path() const { return out_dir_ / (name_ + ".pvd"); }
fs::path PvdSeries::frames_dir() const { return out_dir_ / "frames"; }
fs::path PvdSeries::frame_path(std::size_t index) const {
  return frames_dir() / fmt::format("{}_{:06d}.vtu", name_, index);
}

void PvdSeries::write_index() const { atomic_write_file(pvd_path(), pvd_text(entries_), sync_); }

fs::path PvdSeries::add(const Frame& frame) {
  if (!entries_.empty() && frame.time < entries_.back().time)
    throw std::invalid_argument(fmt::format("tearlab::io::PvdSeries::add: frame time {:.17g} is before the previous "
                                            "frame time {:.17g} in '{}'",
                                            frame.time, entries_.back().time, pvd_path().string()));
  const fs::path file = frame_path(next_index_);
  write_vtu(file, frame, sync_);
  entries_.push_back(PvdEntry{frame.time, (fs::path("frames") / file.filename()).generic_string()});
  try {
    write_index();
  } catch (...) {
    entries_.pop_back();
    throw;
  }
  ++next_index_;
  return file;
}

}  // namespace tearlab::io
