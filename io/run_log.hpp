#pragma once
// tearlab::io — the run log (OUT/log.txt) and console progress display.
//
// Log line format (file and console):
//   2025-06-01 12:34:56.789 [    12.345 s] INFO  message text
// local wall-clock time with milliseconds, seconds since the RunLog was created, a 5-character
// level (INFO, WARN, ERROR, PROG), the message. A multi-line message gives one prefixed line per
// line. Progress entries read
//   ... PROG  42.0% 420/1000 | 35.2/s | elapsed 0:00:12 | ETA 0:00:16 | <extra>
//
// Console: info and progress go to `console` (stdout by default) unless quiet; warn and error go
// to `error_console` (stderr by default) even when quiet. On a TTY, progress is one line redrawn
// in place with '\r' (at most every tty_interval_s seconds, always at done == total); a log
// message printed meanwhile clears the progress line, prints itself and redraws the progress
// line below. On a non-TTY console (pipe, file, batch job) a progress line is printed at most
// every console_interval_s seconds, and at done == total.
// The file gets a progress entry at most every file_interval_s seconds, plus the first and the
// last (done == total) of a run of progress calls, never one per update.
//
// Crash safety: every log line is written to the file with a single write(2) (O_APPEND, no
// user-space buffer), so after a `kill -9` log.txt ends on a complete line and holds every line
// logged before the kill. Thread-safe: all members may be called from several threads.

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>
#include <string_view>

namespace tearlab::io {

enum class LogLevel { info, warn, error, progress };

struct RunLogOptions {
  bool quiet = false;                  ///< no info/progress on the console
  bool append = false;                 ///< append to an existing log (restart) instead of truncating
  double tty_interval_s = 0.2;         ///< min. seconds between redraws of the TTY progress line
  double console_interval_s = 10.0;    ///< min. seconds between progress lines on a non-TTY console
  double file_interval_s = 60.0;       ///< min. seconds between progress entries in the log file
  std::FILE* console = stdout;         ///< info/progress console stream (nullptr: none)
  std::FILE* error_console = stderr;   ///< warn/error console stream (nullptr: none)
  int tty = -1;                        ///< -1: detect with isatty(console); 0: not a TTY; 1: TTY
};

/// "H:MM:SS" for a non-negative duration in seconds (rounded down to whole seconds; days roll
/// into the hours, e.g. "27:03:05"); "--:--:--" for a negative or non-finite value.
std::string format_duration(double seconds);

/// Rate with an SI suffix and "/s": 0.5 -> "0.500/s", 35.2 -> "35.2/s", 12345 -> "12.3k/s",
/// 4.5e6 -> "4.50M/s".
std::string format_rate(double per_second);

/// The process's resident memory [bytes] from /proc/self/status: the peak so far (VmHWM) and
/// the current (VmRSS); 0 where unavailable (not Linux).
std::uint64_t peak_resident_bytes();
std::uint64_t current_resident_bytes();
/// Give the free memory the allocator holds back to the system (glibc malloc_trim; nothing
/// elsewhere), e.g. after a construction phase whose temporaries left holes in the heap that the
/// large arrays allocated next (mapped on their own) would not reuse.
void release_free_memory();

class RunLog {
 public:
  /// Open (truncate, or append when options.append) the log file at `path`.
  /// Throws std::runtime_error naming `path` if it cannot be opened.
  RunLog(const std::filesystem::path& path, bool quiet = false);
  RunLog(const std::filesystem::path& path, const RunLogOptions& options);
  ~RunLog();
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;

  void info(std::string_view message);
  void warn(std::string_view message);
  void error(std::string_view message);
  void log(LogLevel level, std::string_view message);

  /// Report progress `done` of `total` work units (steps, frames, ...): percentage, rate since
  /// the first progress call of this run of calls (a `done` below the previous value starts a new
  /// run), elapsed time and ETA = (total - done) / rate, followed by `extra` (e.g. "t=12.5
  /// F=0.031"). Cheap when throttled: no formatting unless something is printed.
  void progress(std::uint64_t done, std::uint64_t total, std::string_view extra = {});

  /// Finish a TTY progress line (newline) so later console output starts on a fresh line.
  void end_progress();

  const std::filesystem::path& path() const { return path_; }
  /// Seconds since construction (steady clock).
  double elapsed() const;

 private:
  void write_line_locked(LogLevel level, std::string_view message);
  std::string prefix(LogLevel level) const;
  void clear_tty_line_locked();

  std::filesystem::path path_;
  RunLogOptions opt_;
  bool tty_ = false;
  int fd_ = -1;
  mutable std::mutex mutex_;
  std::chrono::steady_clock::time_point start_;

  // progress state
  bool progress_active_ = false;   // a run of progress calls is in progress
  bool tty_line_shown_ = false;    // the TTY currently shows an unterminated progress line
  std::string tty_line_;           // its text (for redraw after a log message)
  std::uint64_t last_done_ = 0;
  std::uint64_t first_done_ = 0;
  std::chrono::steady_clock::time_point first_time_, last_console_, last_file_;
};

}  // namespace tearlab::io
