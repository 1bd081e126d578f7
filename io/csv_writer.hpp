#pragma once
// tearlab::io — time-history CSV files (OUT/history.csv, OUT/crack_path.csv) and their reader.
//
// File format:
//   # units: non-dimensional (h = 1, E = 1, rho = 1)      <- comment lines, each starting "# "
//   # scenario: ...                                          (free text, one per given line)
//   time [t0],tool_x [h],force [E h^2]                       <- exactly one header line
//   0,0.5,1.2500000000000001e-05                             <- one row per sample
//   ...
// * Header: one entry per column, `name [unit]` (name, one space, unit in brackets), joined by
//   ',' with no spaces around the commas. An empty unit is written as "[-]" (dimensionless).
//   Names contain no ',', '[', ']', spaces or control characters; units no ',', '[', ']' or
//   control characters.
// * At least one comment line states the units system and starts with "units:". If the caller
//   gives none, the writer puts `# units: non-dimensional (h = 1, E = 1, rho = 1)` first.
// * Values: printf "%.17g" (17 significant digits), which reads back to the identical double;
//   non-finite values are written "nan", "inf", "-inf" (std::strtod reads them back).
// * Column conventions: the first column is the sample's time or a monotone counter (restart
//   truncation keys on it); the sheet lies in z = 0 with x along the tool path, y across.
//
// Crash safety: each row is formatted in memory and handed to the kernel with a single write(2)
// on a file opened with O_APPEND, so a `kill -9` of the process leaves the file ending on a
// complete line (the row is either entirely in the file or absent). There is no user-space
// buffer to lose. Power loss can still drop the last rows unless sync() is called; a torn last
// line (no terminating '\n') is ignored by read_csv and cut off by append-mode reopening.

#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace tearlab::io {

/// Units line used when the caller gives none (without the leading "# ").
inline constexpr const char* kNonDimensionalUnits = "units: non-dimensional (h = 1, E = 1, rho = 1)";

/// One CSV column: its name and its unit (e.g. {"tool_x", "h"}, {"time", "t0"}).
struct CsvColumn {
  std::string name;
  std::string unit;
};

/// The header line for `columns`: "name [unit],name [unit],...". Throws std::invalid_argument for
/// an empty column list, an empty, duplicated or ill-formed name, or an ill-formed unit.
std::string csv_header_line(const std::vector<CsvColumn>& columns);

/// Appends rows of doubles to a CSV file with a units comment and a `name [unit]` header.
/// Move-only; the file is closed by the destructor. Not thread-safe: one writer thread.
class CsvWriter {
 public:
  /// Create (truncate) `path` and write the comment lines (each prefixed "# ") and the header.
  /// append = true (restart): if `path` exists and has a header line, that header must equal
  /// csv_header_line(columns) (else std::runtime_error naming the path and both headers); the
  /// existing comments and rows are kept, a torn last line is cut off, rows whose first value is
  /// > keep_rows_until (or NaN) are dropped (the file is then rewritten atomically), and new rows
  /// are appended. If `path` is missing or holds no header yet, append behaves like create.
  /// Throws std::runtime_error naming `path` when the file cannot be opened or written.
  CsvWriter(const std::filesystem::path& path, std::vector<CsvColumn> columns,
            std::vector<std::string> header_comment_lines = {}, bool append = false,
            double keep_rows_until = std::numeric_limits<double>::infinity());
  ~CsvWriter();
  CsvWriter(CsvWriter&& other) noexcept;
  CsvWriter& operator=(CsvWriter&& other) noexcept;
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// Write one row; n must equal the number of columns (std::invalid_argument otherwise).
  /// One write(2) per row. Throws std::runtime_error naming the path on an I/O error.
  void write_row(const double* values, std::size_t n);
  void write_row(const std::vector<double>& values) { write_row(values.data(), values.size()); }
  void write_row(std::initializer_list<double> values) { write_row(values.begin(), values.size()); }
  void write_row(const Eigen::Ref<const Eigen::VectorXd>& values) {
    write_row(values.data(), static_cast<std::size_t>(values.size()));
  }

  /// fsync(2) the file: rows written so far survive a power loss.
  void sync();

  const std::filesystem::path& path() const { return path_; }
  const std::vector<CsvColumn>& columns() const { return columns_; }
  /// Data rows in the file (kept rows from an appended file included).
  std::size_t rows() const { return rows_; }

 private:
  void write_all(const char* p, std::size_t n);
  void close_fd() noexcept;

  std::filesystem::path path_;
  std::vector<CsvColumn> columns_;
  int fd_ = -1;
  std::size_t rows_ = 0;
  std::string buffer_;
};

/// A CSV file read back: comment lines (without "# "), header names and units, and the values
/// as a rows x columns matrix.
struct CsvTable {
  std::vector<std::string> comments;
  std::vector<std::string> names;
  std::vector<std::string> units;  // "" where the header entry had no "[unit]"
  Eigen::MatrixXd data;            // rows() = samples, cols() = names.size()

  /// Index of column `name`; throws std::out_of_range naming it if absent.
  std::size_t index_of(const std::string& name) const;
  /// Column `name` as a vector of samples.
  Eigen::VectorXd column(const std::string& name) const { return data.col(static_cast<Eigen::Index>(index_of(name))); }
};

/// Read a CSV file in the format above (also plain numeric CSVs with a header line): lines
/// starting with '#' are comments, empty lines are skipped, the first other line is the header,
/// every further line must hold as many numbers as the header has entries. A last line without
/// a terminating '\n' is treated as torn by a crash and ignored. Throws std::runtime_error
/// naming the path (and line number) for a missing file, no header, or a malformed row.
CsvTable read_csv(const std::filesystem::path& path);

/// Restart of a CSV file whose time is not its first column (e.g. crack_path.csv, time in column
/// 3, counted from 0): keeps the comment lines, the header and the data rows whose value in
/// `column` is <= t_keep; drops later rows, rows without a readable value there and a torn last
/// line (no '\n'); rewrites the file atomically when it dropped anything. A missing file is left
/// missing. (CsvWriter's own restart truncation keys on the first column.)
void keep_csv_rows_until(const std::filesystem::path& path, int column, double t_keep);

}  // namespace tearlab::io
