#include "io/json_summary.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

namespace tearlab::io {

namespace {

std::atomic<unsigned long> g_temp_counter{0};

[[noreturn]] void throw_errno(std::string_view what, const std::filesystem::path& path, int err) {
  throw std::runtime_error(fmt::format("tearlab::io: cannot {} '{}': {}", what, path.string(),
                                       std::strerror(err)));
}

/// fsync the directory holding a just-renamed file so that the rename itself is durable.
void sync_directory(const std::filesystem::path& dir) {
  const std::filesystem::path d = dir.empty() ? std::filesystem::path(".") : dir;
  const int fd = ::open(d.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw_errno("open directory for fsync", d, errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw_errno("fsync directory", d, err);
}

/// True when `s` is `.tmp.<digits>.<digits>` at its end (the suffix of our temporary names).
bool has_temp_suffix(std::string_view s) {
  const auto pos = s.rfind(".tmp.");
  if (pos == std::string_view::npos) return false;
  std::string_view rest = s.substr(pos + 5);
  const auto dot = rest.find('.');
  if (dot == std::string_view::npos || dot == 0 || dot + 1 == rest.size()) return false;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    if (i == dot) continue;
    if (rest[i] < '0' || rest[i] > '9') return false;
  }
  return true;
}

}  // namespace

namespace {

// The temporary file of an atomic write of `path`: `.<name>.tmp.<pid>.<counter>` beside it.
std::filesystem::path temporary_for(const std::filesystem::path& path) {
  if (path.filename().empty())
    throw std::runtime_error(fmt::format("tearlab::io: cannot write '{}': not a file name", path.string()));
  return path.parent_path() / fmt::format(".{}.tmp.{}.{}", path.filename().string(), static_cast<long>(::getpid()),
                                          g_temp_counter.fetch_add(1));
}

// Renames the finished temporary onto `path` (removing it on failure), then fsyncs the directory
// when `sync`.
void publish(const std::filesystem::path& tmp, const std::filesystem::path& path, bool sync) {
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw_errno("rename temporary file onto", path, err);
  }
  if (sync) sync_directory(path.parent_path());
}

}  // namespace

void atomic_write_file(const std::filesystem::path& path, std::string_view bytes, bool sync) {
  const std::filesystem::path tmp = temporary_for(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) throw_errno("create temporary file for", path, errno);

  auto fail = [&](std::string_view what, int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw_errno(what, path, err);
  };
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write", errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (sync && ::fsync(fd) != 0) fail("fsync", errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw_errno("close", path, err);
  }
  publish(tmp, path, sync);
}

void atomic_write_file_with(const std::filesystem::path& path,
                            const std::function<void(const std::filesystem::path&)>& write_temporary, bool sync) {
  const std::filesystem::path tmp = temporary_for(path);
  try {
    write_temporary(tmp);
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
  if (sync) {
    const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
      const int err = errno;
      ::unlink(tmp.c_str());
      throw_errno("open for fsync", path, err);
    }
    const int rc = ::fsync(fd);
    const int err = errno;
    ::close(fd);
    if (rc != 0) {
      ::unlink(tmp.c_str());
      throw_errno("fsync", path, err);
    }
  }
  publish(tmp, path, sync);
}

std::size_t remove_atomic_temp_files(const std::filesystem::path& dir, std::string_view prefix) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return 0;
  std::size_t removed = 0;
  const std::string lead = "." + std::string(prefix);
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file(ec)) continue;
    const std::string name = entry.path().filename().string();
    if (name.compare(0, lead.size(), lead) != 0 || !has_temp_suffix(name)) continue;
    if (std::filesystem::remove(entry.path(), ec)) ++removed;
  }
  return removed;
}

std::string read_file_bytes(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw_errno("open for reading", path, errno);
  std::string out;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throw_errno("read", path, err);
    }
    out.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return out;
}

void write_json_summary(const std::filesystem::path& path, const nlohmann::json& summary, bool sync) {
  std::string text = summary.dump(2, ' ', /*ensure_ascii=*/false,
                                  nlohmann::json::error_handler_t::replace);
  text.push_back('\n');
  atomic_write_file(path, text, sync);
}

nlohmann::json read_json_file(const std::filesystem::path& path) {
  const std::string text = read_file_bytes(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(fmt::format("tearlab::io: '{}' is not valid JSON: {}", path.string(), e.what()));
  }
}

}  // namespace tearlab::io
