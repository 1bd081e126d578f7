#include "io/csv_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <limits>
#include <set>
#include <stdexcept>
#include <string_view>
#include <utility>

#include <fmt/format.h>

#include "io/json_summary.hpp"

namespace tearlab::io {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void throw_io(std::string_view what, const fs::path& path, int err) {
  throw std::runtime_error(
      fmt::format("tearlab::io::CsvWriter: cannot {} '{}': {}", what, path.string(), std::strerror(err)));
}

bool is_control(char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }

/// Split `text` into lines. `complete` receives whether the last line ended with '\n'.
std::vector<std::string_view> split_lines(std::string_view text, bool& last_complete) {
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  last_complete = true;
  while (start < text.size()) {
    const std::size_t nl = text.find('\n', start);
    if (nl == std::string_view::npos) {
      lines.push_back(text.substr(start));
      last_complete = false;
      break;
    }
    std::string_view line = text.substr(start, nl - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    start = nl + 1;
  }
  return lines;
}

bool is_blank(std::string_view s) {
  for (char c : s)
    if (c != ' ' && c != '\t' && c != '\r') return false;
  return true;
}

/// Parse the first comma-separated value of a data line (for restart truncation).
double first_value(std::string_view line) {
  const std::string head(line.substr(0, line.find(',')));
  char* end = nullptr;
  const double v = std::strtod(head.c_str(), &end);
  return end == head.c_str() ? std::numeric_limits<double>::quiet_NaN() : v;
}

}  // namespace

std::string csv_header_line(const std::vector<CsvColumn>& columns) {
  if (columns.empty()) throw std::invalid_argument("tearlab::io::csv_header_line: no columns");
  std::set<std::string> seen;
  std::string out;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const auto& c = columns[i];
    if (c.name.empty()) throw std::invalid_argument(fmt::format("tearlab::io::csv_header_line: column {} has no name", i));
    for (char ch : c.name)
      if (ch == ',' || ch == '[' || ch == ']' || ch == ' ' || is_control(ch))
        throw std::invalid_argument(fmt::format("tearlab::io::csv_header_line: bad column name '{}'", c.name));
    for (char ch : c.unit)
      if (ch == ',' || ch == '[' || ch == ']' || is_control(ch))
        throw std::invalid_argument(
            fmt::format("tearlab::io::csv_header_line: bad unit '{}' of column '{}'", c.unit, c.name));
    if (!seen.insert(c.name).second)
      throw std::invalid_argument(fmt::format("tearlab::io::csv_header_line: column '{}' appears twice", c.name));
    if (i) out += ',';
    out += c.name;
    out += " [";
    out += c.unit.empty() ? std::string("-") : c.unit;
    out += ']';
  }
  return out;
}

CsvWriter::CsvWriter(const fs::path& path, std::vector<CsvColumn> columns, std::vector<std::string> header_comment_lines,
                     bool append, double keep_rows_until)
    : path_(path), columns_(std::move(columns)) {
  const std::string header = csv_header_line(columns_);
  for (const auto& line : header_comment_lines)
    for (char ch : line)
      if (ch == '\n' || ch == '\r')
        throw std::invalid_argument(fmt::format("tearlab::io::CsvWriter: comment line for '{}' contains a newline",
                                                path_.string()));

  std::error_code ec;
  bool reuse = false;
  if (append && fs::exists(path_, ec)) {
    const std::string text = read_file_bytes(path_);
    bool last_complete = true;
    const auto lines = split_lines(text, last_complete);
    const std::size_t n_complete = last_complete ? lines.size() : lines.size() - 1;
    std::string kept;
    bool have_header = false;
    bool changed = !last_complete;
    for (std::size_t i = 0; i < n_complete; ++i) {
      const std::string_view line = lines[i];
      if (!have_header) {
        kept.append(line).push_back('\n');
        if (line.empty() || line[0] == '#' || is_blank(line)) continue;
        if (line != header)
          throw std::runtime_error(fmt::format(
              "tearlab::io::CsvWriter: cannot append to '{}': its header\n  {}\ndiffers from the expected\n  {}",
              path_.string(), std::string(line), header));
        have_header = true;
        continue;
      }
      if (line.empty() || line[0] == '#' || is_blank(line)) {
        kept.append(line).push_back('\n');
        continue;
      }
      if (!(first_value(line) <= keep_rows_until)) {
        changed = true;
        continue;
      }
      kept.append(line).push_back('\n');
      ++rows_;
    }
    if (have_header) {
      reuse = true;
      if (changed) atomic_write_file(path_, kept);
    } else {
      rows_ = 0;
    }
  }

  if (reuse) {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd_ < 0) throw_io("open for appending", path_, errno);
    return;
  }

  std::string head;
  bool has_units = false;
  for (const auto& line : header_comment_lines)
    if (line.rfind("units:", 0) == 0) has_units = true;
  if (!has_units) head += fmt::format("# {}\n", kNonDimensionalUnits);
  for (const auto& line : header_comment_lines) head += fmt::format("# {}\n", line);
  head += header;
  head += '\n';
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0666);
  if (fd_ < 0) throw_io("create", path_, errno);
  write_all(head.data(), head.size());
}

CsvWriter::~CsvWriter() { close_fd(); }

CsvWriter::CsvWriter(CsvWriter&& other) noexcept
    : path_(std::move(other.path_)),
      columns_(std::move(other.columns_)),
      fd_(std::exchange(other.fd_, -1)),
      rows_(other.rows_),
      buffer_(std::move(other.buffer_)) {}

CsvWriter& CsvWriter::operator=(CsvWriter&& other) noexcept {
  if (this != &other) {
    close_fd();
    path_ = std::move(other.path_);
    columns_ = std::move(other.columns_);
    fd_ = std::exchange(other.fd_, -1);
    rows_ = other.rows_;
    buffer_ = std::move(other.buffer_);
  }
  return *this;
}

void CsvWriter::close_fd() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void CsvWriter::write_all(const char* p, std::size_t n) {
  if (fd_ < 0) throw std::runtime_error(fmt::format("tearlab::io::CsvWriter: '{}' is not open", path_.string()));
  while (n > 0) {
    const ssize_t w = ::write(fd_, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw_io("write", path_, errno);
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

void CsvWriter::write_row(const double* values, std::size_t n) {
  if (n != columns_.size())
    throw std::invalid_argument(fmt::format("tearlab::io::CsvWriter: row with {} values for {} columns in '{}'", n,
                                            columns_.size(), path_.string()));
  buffer_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (i) buffer_ += ',';
    const double v = values[i];
    if (std::isnan(v))
      buffer_ += "nan";
    else if (std::isinf(v))
      buffer_ += v > 0 ? "inf" : "-inf";
    else
      fmt::format_to(std::back_inserter(buffer_), "{:.17g}", v);
  }
  buffer_ += '\n';
  write_all(buffer_.data(), buffer_.size());
  ++rows_;
}

void CsvWriter::sync() {
  if (fd_ >= 0 && ::fsync(fd_) != 0) throw_io("fsync", path_, errno);
}

// ------------------------------------------------------------------ reading
std::size_t CsvTable::index_of(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return i;
  throw std::out_of_range("tearlab::io::CsvTable: no column '" + name + "'");
}

CsvTable read_csv(const fs::path& path) {
  std::string text;
  try {
    text = read_file_bytes(path);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("tearlab::io::read_csv: ") + e.what());
  }
  bool last_complete = true;
  const auto lines = split_lines(text, last_complete);
  const std::size_t n_complete = last_complete ? lines.size() : lines.size() - 1;

  CsvTable t;
  bool have_header = false;
  std::vector<double> values;
  std::size_t rows = 0;
  for (std::size_t li = 0; li < n_complete; ++li) {
    const std::string_view line = lines[li];
    if (!line.empty() && line[0] == '#') {
      std::string_view c = line.substr(1);
      if (!c.empty() && c[0] == ' ') c.remove_prefix(1);
      t.comments.emplace_back(c);
      continue;
    }
    if (is_blank(line)) continue;
    if (!have_header) {
      std::size_t start = 0;
      for (;;) {
        const std::size_t comma = line.find(',', start);
        std::string_view item = line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
        while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
        while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
        const std::size_t br = item.find(" [");
        if (br != std::string_view::npos && !item.empty() && item.back() == ']') {
          t.names.emplace_back(item.substr(0, br));
          t.units.emplace_back(item.substr(br + 2, item.size() - br - 3));
        } else {
          t.names.emplace_back(item);
          t.units.emplace_back();
        }
        if (comma == std::string_view::npos) break;
        start = comma + 1;
      }
      have_header = true;
      continue;
    }
    const std::string row(line);
    const char* p = row.c_str();
    std::size_t count = 0;
    for (;;) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p)
        throw std::runtime_error(fmt::format("tearlab::io::read_csv: '{}' line {}: not a number at column {}",
                                             path.string(), li + 1, count + 1));
      values.push_back(v);
      ++count;
      while (*end == ' ' || *end == '\t' || *end == '\r') ++end;
      if (*end == '\0') break;
      if (*end != ',')
        throw std::runtime_error(fmt::format("tearlab::io::read_csv: '{}' line {}: unexpected character '{}'",
                                             path.string(), li + 1, *end));
      p = end + 1;
    }
    if (count != t.names.size())
      throw std::runtime_error(fmt::format("tearlab::io::read_csv: '{}' line {}: {} values for {} columns",
                                           path.string(), li + 1, count, t.names.size()));
    ++rows;
  }
  if (!have_header) throw std::runtime_error(fmt::format("tearlab::io::read_csv: '{}' has no header line", path.string()));
  const Eigen::Index nc = static_cast<Eigen::Index>(t.names.size());
  t.data.resize(static_cast<Eigen::Index>(rows), nc);
  for (std::size_t r = 0; r < rows; ++r)
    for (Eigen::Index c = 0; c < nc; ++c)
      t.data(static_cast<Eigen::Index>(r), c) = values[r * t.names.size() + static_cast<std::size_t>(c)];
  return t;
}

void keep_csv_rows_until(const fs::path& path, int column, double t_keep) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return;
  const std::string text = read_file_bytes(path);
  std::string kept;
  kept.reserve(text.size());
  bool header = false, dropped = false;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) {
      dropped = true;  // torn last line
      break;
    }
    const std::string_view line(text.data() + pos, end - pos);
    bool keep = true;
    if (!line.empty() && line[0] != '#') {
      if (!header) {
        header = true;
      } else {
        std::size_t f = 0;
        for (int commas = 0; commas < column && f != std::string_view::npos; ++commas) {
          f = line.find(',', f);
          if (f != std::string_view::npos) ++f;
        }
        keep = false;
        if (f != std::string_view::npos) {
          const std::string field(line.substr(f, line.find(',', f) - f));
          char* stop = nullptr;
          const double t = std::strtod(field.c_str(), &stop);
          keep = stop != field.c_str() && *stop == '\0' && t <= t_keep;
        }
      }
    }
    if (keep)
      kept.append(text, pos, end - pos + 1);
    else
      dropped = true;
    pos = end + 1;
  }
  if (dropped) atomic_write_file(path, kept);
}

}  // namespace tearlab::io
