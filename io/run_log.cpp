#include "io/run_log.hpp"

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include <fmt/format.h>

namespace tearlab::io {

namespace {
std::uint64_t proc_status_kb(const char* key) {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return 0;
  char line[256];
  std::uint64_t kb = 0;
  const std::size_t n = std::strlen(key);
  while (std::fgets(line, sizeof line, f))
    if (std::strncmp(line, key, n) == 0) {
      kb = std::strtoull(line + n, nullptr, 10);
      break;
    }
  std::fclose(f);
  return kb;
}
}  // namespace

std::uint64_t peak_resident_bytes() { return proc_status_kb("VmHWM:") * 1024; }
std::uint64_t current_resident_bytes() { return proc_status_kb("VmRSS:") * 1024; }

void release_free_memory() {
#ifdef __GLIBC__
  malloc_trim(0);
#endif
}

namespace {

const char* level_name(LogLevel l) {
  switch (l) {
    case LogLevel::info: return "INFO ";
    case LogLevel::warn: return "WARN ";
    case LogLevel::error: return "ERROR";
    case LogLevel::progress: return "PROG ";
  }
  return "?    ";
}

double seconds_between(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

void write_fd(int fd, const std::string& s) {
  const char* p = s.data();
  std::size_t n = s.size();
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return;  // a full disk must not kill the run: the console still shows the message
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

}  // namespace

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--:--";
  const auto s = static_cast<long long>(seconds);
  return fmt::format("{}:{:02d}:{:02d}", s / 3600, (s / 60) % 60, s % 60);
}

std::string format_rate(double r) {
  if (!std::isfinite(r) || r < 0) return "--/s";
  const char* suffix = "";
  if (r >= 1e9) {
    r /= 1e9;
    suffix = "G";
  } else if (r >= 1e6) {
    r /= 1e6;
    suffix = "M";
  } else if (r >= 1e3) {
    r /= 1e3;
    suffix = "k";
  }
  if (r >= 100) return fmt::format("{:.0f}{}/s", r, suffix);
  if (r >= 10) return fmt::format("{:.1f}{}/s", r, suffix);
  if (r >= 1) return fmt::format("{:.2f}{}/s", r, suffix);
  return fmt::format("{:.3f}{}/s", r, suffix);
}

RunLog::RunLog(const std::filesystem::path& path, bool quiet) : RunLog(path, [&] {
  RunLogOptions o;
  o.quiet = quiet;
  return o;
}()) {}

RunLog::RunLog(const std::filesystem::path& path, const RunLogOptions& options)
    : path_(path), opt_(options), start_(std::chrono::steady_clock::now()) {
  const int flags = O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | (opt_.append ? 0 : O_TRUNC);
  fd_ = ::open(path_.c_str(), flags, 0666);
  if (fd_ < 0)
    throw std::runtime_error(
        fmt::format("tearlab::io::RunLog: cannot open '{}': {}", path_.string(), std::strerror(errno)));
  if (opt_.tty >= 0)
    tty_ = opt_.tty == 1;
  else
    tty_ = opt_.console != nullptr && ::isatty(::fileno(opt_.console)) == 1;
  first_time_ = last_console_ = last_file_ = start_;
}

RunLog::~RunLog() {
  end_progress();
  if (fd_ >= 0) ::close(fd_);
}

double RunLog::elapsed() const { return seconds_between(start_, std::chrono::steady_clock::now()); }

std::string RunLog::prefix(LogLevel level) const {
  const auto now = std::chrono::system_clock::now();
  const std::time_t tt = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  ::localtime_r(&tt, &tm);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S", &tm);
  return fmt::format("{}.{:03d} [{:10.3f} s] {} ", date, static_cast<int>(ms), elapsed(), level_name(level));
}

void RunLog::clear_tty_line_locked() {
  if (tty_line_shown_ && opt_.console != nullptr) {
    std::fputs("\r\033[K", opt_.console);
    std::fflush(opt_.console);
  }
  tty_line_shown_ = false;
}

void RunLog::write_line_locked(LogLevel level, std::string_view message) {
  std::string text;
  const std::string pre = prefix(level);
  std::size_t start = 0;
  for (;;) {
    const std::size_t nl = message.find('\n', start);
    text += pre;
    text.append(message.substr(start, nl == std::string_view::npos ? std::string_view::npos : nl - start));
    text += '\n';
    if (nl == std::string_view::npos) break;
    start = nl + 1;
  }
  write_fd(fd_, text);

  std::FILE* out = (level == LogLevel::warn || level == LogLevel::error) ? opt_.error_console
                   : opt_.quiet                                          ? nullptr
                                                                         : opt_.console;
  if (out == nullptr) return;
  const bool redraw = tty_line_shown_;
  clear_tty_line_locked();
  std::fputs(text.c_str(), out);
  std::fflush(out);
  if (redraw && !opt_.quiet && opt_.console != nullptr) {
    std::fputs(tty_line_.c_str(), opt_.console);
    std::fflush(opt_.console);
    tty_line_shown_ = true;
  }
}

void RunLog::log(LogLevel level, std::string_view message) {
  std::lock_guard<std::mutex> lock(mutex_);
  write_line_locked(level, message);
}
void RunLog::info(std::string_view message) { log(LogLevel::info, message); }
void RunLog::warn(std::string_view message) { log(LogLevel::warn, message); }
void RunLog::error(std::string_view message) { log(LogLevel::error, message); }

void RunLog::progress(std::uint64_t done, std::uint64_t total, std::string_view extra) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  bool first = false;
  if (!progress_active_ || done < last_done_) {
    progress_active_ = true;
    first = true;
    first_done_ = done;
    first_time_ = now;
  }
  last_done_ = done;
  const bool finished = total > 0 && done >= total;

  const bool console_on = !opt_.quiet && opt_.console != nullptr;
  const double console_gap = tty_ ? opt_.tty_interval_s : opt_.console_interval_s;
  const bool to_console = console_on && (first || finished || seconds_between(last_console_, now) >= console_gap);
  const bool to_file = first || finished || seconds_between(last_file_, now) >= opt_.file_interval_s;
  if (!to_console && !to_file) return;

  const double dt = seconds_between(first_time_, now);
  const double rate = dt > 0 ? static_cast<double>(done - first_done_) / dt : 0.0;
  const double remaining = static_cast<double>(total > done ? total - done : 0);
  const double eta = finished ? 0.0 : (rate > 0 ? remaining / rate : -1.0);
  const double pct = total > 0 ? 100.0 * static_cast<double>(std::min(done, total)) / static_cast<double>(total) : 0.0;
  std::string body = fmt::format("{:5.1f}% {}/{} | {} | elapsed {} | ETA {}", pct, done, total,
                                 rate > 0 ? format_rate(rate) : std::string("--/s"), format_duration(elapsed()),
                                 format_duration(eta));
  if (!extra.empty()) {
    body += " | ";
    body.append(extra);
  }

  if (to_file) {
    last_file_ = now;
    write_fd(fd_, prefix(LogLevel::progress) + body + "\n");
  }
  if (to_console) {
    last_console_ = now;
    if (tty_) {
      tty_line_ = "\r\033[K" + body;
      std::fputs(tty_line_.c_str(), opt_.console);
      tty_line_shown_ = true;
      if (finished) {
        std::fputc('\n', opt_.console);
        tty_line_shown_ = false;
      }
    } else {
      const std::string line = prefix(LogLevel::progress) + body + "\n";
      std::fputs(line.c_str(), opt_.console);
    }
    std::fflush(opt_.console);
  }
  if (finished) progress_active_ = false;
}

void RunLog::end_progress() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (tty_line_shown_ && opt_.console != nullptr) {
    std::fputc('\n', opt_.console);
    std::fflush(opt_.console);
  }
  tty_line_shown_ = false;
  progress_active_ = false;
}

}  // namespace tearlab::io
