#include "io/vtk_writer.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <system_error>

#include <fstream>

#include <fmt/format.h>
#include <zlib.h>

#include <vtkNew.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>

#include "io/json_summary.hpp"

namespace tearlab::io {

namespace fs = std::filesystem;

// ------------------------------------------------------------------ Frame: building and checks
namespace {

constexpr const char* kTimeValue = "TimeValue";

[[noreturn]] void invalid(const std::string& msg) { throw std::invalid_argument("tearlab::io::Frame: " + msg); }

/// True when v is an integer in the range of a VTK Int32 array.
bool is_int32(double v) {
  return v == std::floor(v) && v >= static_cast<double>(INT_MIN) && v <= static_cast<double>(INT_MAX);
}

void check_field(const Field& f, std::size_t count, const char* where) {
  if (f.name.empty()) invalid(fmt::format("{} field with an empty name", where));
  if (f.components < 1)
    invalid(fmt::format("{} field '{}' has {} components (must be >= 1)", where, f.name, f.components));
  if (f.on_demand()) {
    if (!f.values.empty())
      invalid(fmt::format("{} field '{}' is made on demand but also has {} stored values", where, f.name,
                          f.values.size()));
    return;  // values checked as they are made (write_vtu)
  }
  const std::size_t expected = static_cast<std::size_t>(f.components) * count;
  if (f.values.size() != expected)
    invalid(fmt::format("{} field '{}' has {} values, expected {} components x {} {}s = {}", where, f.name,
                        f.values.size(), f.components, count, where, expected));
  if (f.is_integer) {
    for (std::size_t i = 0; i < f.values.size(); ++i) {
      const double v = f.values[i];
      if (!is_int32(v))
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

Field make_fill_field(const char* where, const std::string& name, int components, TupleFill fill, bool is_integer) {
  if (!fill) invalid(fmt::format("{} field '{}' made on demand without a fill function", where, name));
  Field f;
  f.name = name;
  f.components = components;
  f.is_integer = is_integer;
  f.fill = std::move(fill);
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
  if (lines_fill) invalid("add_cell on a frame whose line cells are made on demand");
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

Frame& Frame::add_point_fill(const std::string& name, int components, TupleFill fill, bool is_integer) {
  return add_point_field(make_fill_field("point", name, components, std::move(fill), is_integer));
}
Frame& Frame::add_cell_fill(const std::string& name, int components, TupleFill fill, bool is_integer) {
  return add_cell_field(make_fill_field("cell", name, components, std::move(fill), is_integer));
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
  if (points_fill && points.cols() != 0) invalid("points are made on demand but also stored");
  if (!points.allFinite()) invalid("points contain NaN or inf");
  if (!std::isfinite(time)) invalid("time is not finite");

  if (lines_fill) {
    if (!cell_types.empty() || !cell_offsets.empty() || !connectivity.empty())
      invalid("line cells are made on demand but cell arrays are also stored");
  } else if (m == 0) {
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

Frame lines_on_demand(std::size_t n_points, TupleFill points, std::size_t n_lines, LineFill lines) {
  if (!points || !lines) invalid("lines_on_demand needs both a point and a line fill function");
  Frame f;
  f.fill_points = n_points;
  f.points_fill = std::move(points);
  f.fill_lines = n_lines;
  f.lines_fill = std::move(lines);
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

// The appended, zlib-compressed layout of vtkXMLWriter: every array is a header of UInt64
// [number of blocks, block size, uncompressed size of the last block (0: it is full),
// compressed size of each block] followed by the blocks, each compressed on its own (zlib
// compress2). The XML part names each array with its byte offset into the appended data.
constexpr std::size_t kBlockBytes = 32768;
constexpr int kZlibLevel = 5;
constexpr std::size_t kFillTuples = 4096;  // tuples made per call of a fill function
constexpr int kOffsetWidth = 20;           // characters reserved for an offset in the XML

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

/// The file being written, with its path for error messages.
class VtuFile {
 public:
  VtuFile(const fs::path& tmp, const fs::path& target) : target_(target) {
    out_.open(tmp, std::ios::binary | std::ios::trunc);
    if (!out_) fail("cannot open the temporary file");
    zbuf_.resize(compressBound(kBlockBytes));
  }
  void text(const std::string& s) { write(s.data(), s.size()); }
  std::uint64_t pos() {
    const auto p = out_.tellp();
    if (p < 0) fail("cannot tell the file position");
    return static_cast<std::uint64_t>(p);
  }
  void seek(std::uint64_t p) {
    out_.seekp(static_cast<std::streamoff>(p));
    if (!out_) fail("cannot seek");
  }
  void write(const void* data, std::size_t bytes) {
    out_.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
    if (!out_) fail("write failed (disk full?)");
  }
  void close() {
    out_.close();
    if (out_.fail()) fail("closing failed");
  }
  [[noreturn]] void fail(const char* what) const {
    throw std::runtime_error(fmt::format("tearlab::io::write_vtu: {} while writing '{}'", what, target_.string()));
  }

  /// One compressed array of `bytes` uncompressed bytes, fed in pieces of any size through add().
  void begin_array(std::uint64_t bytes) {
    blocks_ = static_cast<std::size_t>((bytes + kBlockBytes - 1) / kBlockBytes);
    last_ = static_cast<std::size_t>(bytes % kBlockBytes);
    expected_ = bytes;
    fed_ = 0;
    sizes_.clear();
    block_.clear();
    header_at_ = pos();
    std::vector<std::uint64_t> header(3 + blocks_, 0);
    write(header.data(), header.size() * sizeof(std::uint64_t));
  }
  void add(const void* data, std::size_t bytes) {
    const char* p = static_cast<const char*>(data);
    fed_ += bytes;
    while (bytes > 0) {
      const std::size_t take = std::min(bytes, kBlockBytes - block_.size());
      block_.insert(block_.end(), p, p + take);
      p += take;
      bytes -= take;
      if (block_.size() == kBlockBytes) flush_block();
    }
  }
  void end_array() {
    if (!block_.empty()) flush_block();
    if (fed_ != expected_ || sizes_.size() != blocks_) fail("array size mismatch (internal error)");
    const std::uint64_t end = pos();
    std::vector<std::uint64_t> header(3 + blocks_);
    header[0] = blocks_;
    header[1] = kBlockBytes;
    header[2] = last_;
    std::copy(sizes_.begin(), sizes_.end(), header.begin() + 3);
    seek(header_at_);
    write(header.data(), header.size() * sizeof(std::uint64_t));
    seek(end);
  }

 private:
  void flush_block() {
    uLongf zlen = static_cast<uLongf>(zbuf_.size());
    if (compress2(zbuf_.data(), &zlen, reinterpret_cast<const Bytef*>(block_.data()),
                  static_cast<uLong>(block_.size()), kZlibLevel) != Z_OK)
      fail("zlib compression failed");
    write(zbuf_.data(), zlen);
    sizes_.push_back(zlen);
    block_.clear();
  }

  fs::path target_;
  std::ofstream out_;
  std::vector<Bytef> zbuf_;
  std::vector<char> block_;
  std::vector<std::uint64_t> sizes_;
  std::size_t blocks_ = 0, last_ = 0;
  std::uint64_t expected_ = 0, fed_ = 0, header_at_ = 0;
};

/// One array of the file: its XML element and a function that feeds its bytes.
struct ArrayOut {
  std::string open_tag;  // up to (excluding) the offset attribute's value; "\"/>" follows it
  std::uint64_t bytes = 0;
  std::function<void(VtuFile&)> feed;
};

std::string data_array_tag(const char* type, const std::string& name, int components) {
  std::string t = fmt::format("        <DataArray type=\"{}\" Name=\"{}\"", type, xml_escape(name));
  if (components > 1) t += fmt::format(" NumberOfComponents=\"{}\"", components);
  t += " format=\"appended\" offset=\"";
  return t;
}

/// Feed `count` tuples of `components` doubles, from `stored` or made by `fill`, as Float64 or as
/// Int32. Values made on demand are checked here (finite where `check_finite`, integral for Int32);
/// stored ones were checked by Frame::validate().
void feed_values(VtuFile& f, const double* stored, const TupleFill& fill, std::size_t count, int components,
                 bool as_int, bool check_finite, const std::string& what) {
  const std::size_t c = static_cast<std::size_t>(components);
  std::vector<double> buf;
  std::vector<std::int32_t> ibuf;
  for (std::size_t first = 0; first < count; first += kFillTuples) {
    const std::size_t n = std::min(kFillTuples, count - first);
    const double* v = stored ? stored + first * c : nullptr;
    if (!stored) {
      buf.assign(n * c, 0.0);
      fill(first, n, buf.data());
      v = buf.data();
    }
    if (check_finite && !stored)
      for (std::size_t k = 0; k < n * c; ++k)
        if (!std::isfinite(v[k])) invalid(fmt::format("{} has NaN or inf at tuple {}", what, first + k / c));
    if (!as_int) {
      f.add(v, n * c * sizeof(double));
      continue;
    }
    ibuf.resize(n * c);
    for (std::size_t k = 0; k < n * c; ++k) {
      const double x = v[k];
      if (!stored && !is_int32(x))
        invalid(fmt::format("integer {} has the non-integer or out-of-range value {} at index {}", what, x,
                            first * c + k));
      ibuf[k] = static_cast<std::int32_t>(x);
    }
    f.add(ibuf.data(), ibuf.size() * sizeof(std::int32_t));
  }
}

ArrayOut field_array(const Field& fld, std::size_t count, const char* where) {
  ArrayOut a;
  a.open_tag = data_array_tag(fld.is_integer ? "Int32" : "Float64", fld.name, fld.components);
  a.bytes = static_cast<std::uint64_t>(count) * static_cast<std::uint64_t>(fld.components) *
            (fld.is_integer ? sizeof(std::int32_t) : sizeof(double));
  const std::string what = fmt::format("{} field '{}'", where, fld.name);
  a.feed = [&fld, count, what](VtuFile& f) {
    feed_values(f, fld.on_demand() ? nullptr : fld.values.data(), fld.fill, count, fld.components, fld.is_integer,
                false, what);
  };
  return a;
}

ArrayOut string_array(const std::string& key, const std::string& value) {
  ArrayOut a;
  a.open_tag = fmt::format(
      "      <Array type=\"String\" Name=\"{}\" NumberOfTuples=\"1\" format=\"appended\" offset=\"", xml_escape(key));
  a.bytes = value.size() + 1;  // each string ends with a NUL, as vtkXMLWriter writes string arrays
  a.feed = [&value](VtuFile& f) { f.add(value.c_str(), value.size() + 1); };
  return a;
}

/// All arrays of a validated frame, in the order of the XML.
std::vector<ArrayOut> frame_arrays(const Frame& fr) {
  const std::size_t n = fr.point_count(), m = fr.cell_count();
  std::vector<ArrayOut> arrays;

  ArrayOut t;
  t.open_tag =
      "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"appended\" offset=\"";
  t.bytes = sizeof(double);
  t.feed = [&fr](VtuFile& f) { f.add(&fr.time, sizeof(double)); };
  arrays.push_back(std::move(t));
  for (const auto& kv : fr.field_data_strings) arrays.push_back(string_array(kv.first, kv.second));

  for (const auto& fld : fr.point_fields) arrays.push_back(field_array(fld, n, "point"));
  for (const auto& fld : fr.cell_fields) arrays.push_back(field_array(fld, m, "cell"));

  ArrayOut p;
  p.open_tag = data_array_tag("Float64", "Points", 3);
  p.bytes = static_cast<std::uint64_t>(n) * 3 * sizeof(double);
  p.feed = [&fr, n](VtuFile& f) {
    feed_values(f, fr.points_fill ? nullptr : fr.points.data(), fr.points_fill, n, 3, false, true, "points");
  };
  arrays.push_back(std::move(p));

  ArrayOut conn;
  conn.open_tag = data_array_tag("Int64", "connectivity", 1);
  conn.bytes = static_cast<std::uint64_t>(fr.lines_fill ? 2 * m : fr.connectivity.size()) * sizeof(std::int64_t);
  conn.feed = [&fr, n, m](VtuFile& f) {
    if (!fr.lines_fill) {
      f.add(fr.connectivity.data(), fr.connectivity.size() * sizeof(std::int64_t));
      return;
    }
    std::vector<std::int64_t> ids;
    for (std::size_t first = 0; first < m; first += kFillTuples) {
      const std::size_t k = std::min(kFillTuples, m - first);
      ids.assign(2 * k, 0);
      fr.lines_fill(first, k, ids.data());
      for (std::size_t q = 0; q < 2 * k; ++q)
        if (ids[q] < 0 || ids[q] >= static_cast<std::int64_t>(n))
          invalid(fmt::format("connectivity[{}] = {} is outside [0, {})", 2 * first + q, ids[q], n));
      f.add(ids.data(), ids.size() * sizeof(std::int64_t));
    }
  };
  arrays.push_back(std::move(conn));

  ArrayOut off;
  off.open_tag = data_array_tag("Int64", "offsets", 1);
  off.bytes = static_cast<std::uint64_t>(m) * sizeof(std::int64_t);
  off.feed = [&fr, m](VtuFile& f) {
    if (!fr.lines_fill) {  // VTK lists where each cell ends: cell_offsets without its leading 0
      if (m > 0) f.add(fr.cell_offsets.data() + 1, m * sizeof(std::int64_t));
      return;
    }
    std::vector<std::int64_t> o;
    for (std::size_t first = 0; first < m; first += kFillTuples) {
      const std::size_t k = std::min(kFillTuples, m - first);
      o.resize(k);
      for (std::size_t q = 0; q < k; ++q) o[q] = static_cast<std::int64_t>(2 * (first + q + 1));
      f.add(o.data(), k * sizeof(std::int64_t));
    }
  };
  arrays.push_back(std::move(off));

  ArrayOut ty;
  ty.open_tag = data_array_tag("UInt8", "types", 1);
  ty.bytes = m;
  ty.feed = [&fr, m](VtuFile& f) {
    std::vector<std::uint8_t> b;
    for (std::size_t first = 0; first < m; first += kBlockBytes) {
      const std::size_t k = std::min(kBlockBytes, m - first);
      b.resize(k);
      for (std::size_t q = 0; q < k; ++q)
        b[q] = static_cast<std::uint8_t>(fr.lines_fill ? vtk_cell::line : fr.cell_types[first + q]);
      f.add(b.data(), k);
    }
  };
  arrays.push_back(std::move(ty));
  return arrays;
}

void write_vtu_file(VtuFile& f, const Frame& fr) {
  std::vector<ArrayOut> arrays = frame_arrays(fr);
  const std::size_t n_point = fr.point_fields.size(), n_cell = fr.cell_fields.size();
  const std::size_t first_point = 1 + fr.field_data_strings.size();
  const std::size_t points_at = first_point + n_point + n_cell;

  // XML part, with blank offsets to be filled in once the arrays are written
  f.text(
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">\n  <UnstructuredGrid>\n    <FieldData>\n");
  std::vector<std::uint64_t> offset_at(arrays.size());
  for (std::size_t a = 0; a < arrays.size(); ++a) {
    if (a == first_point)
      f.text(fmt::format("    </FieldData>\n    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n"
                         "      <PointData>\n",
                         fr.point_count(), fr.cell_count()));
    if (a == first_point + n_point) f.text("      </PointData>\n      <CellData>\n");
    if (a == points_at) f.text("      </CellData>\n      <Points>\n");
    if (a == points_at + 1) f.text("      </Points>\n      <Cells>\n");
    f.text(arrays[a].open_tag);
    offset_at[a] = f.pos();
    f.text(std::string(kOffsetWidth, ' '));
    f.text("\"/>\n");
  }
  f.text("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _");

  // appended data, array by array
  const std::uint64_t base = f.pos();
  std::vector<std::uint64_t> offsets(arrays.size());
  for (std::size_t a = 0; a < arrays.size(); ++a) {
    offsets[a] = f.pos() - base;
    f.begin_array(arrays[a].bytes);
    arrays[a].feed(f);
    f.end_array();
  }
  f.text("\n  </AppendedData>\n</VTKFile>\n");
  const std::uint64_t end = f.pos();
  for (std::size_t a = 0; a < arrays.size(); ++a) {
    f.seek(offset_at[a]);
    f.text(fmt::format("{}", offsets[a]));  // the rest of the reserved width stays blank
  }
  f.seek(end);
  f.close();
}

}  // namespace

void write_vtu(const fs::path& path, const Frame& frame, bool sync) {
  frame.validate();
  // written straight into the temporary file, array by array and block by block (see the header);
  // a value that fails its check on the way aborts the write and removes the temporary file
  atomic_write_file_with(
      path,
      [&](const fs::path& tmp) {
        VtuFile f(tmp, path);
        write_vtu_file(f, frame);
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
