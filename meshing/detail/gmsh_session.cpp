#include "meshing/detail/gmsh_session.hpp"

#include <gmsh.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace tearlab::meshing::detail {

namespace {
std::recursive_mutex& gmsh_mutex() {
  static std::recursive_mutex m;
  return m;
}
thread_local int t_depth = 0;  // sessions open in this thread
}  // namespace

GmshSession::GmshSession() {
  gmsh_mutex().lock();
  if (t_depth++ == 0) {
    try {
      gmsh::initialize(0, nullptr, false);
      gmsh::option::setNumber("General.Terminal", 0);
      gmsh::logger::start();
    } catch (const std::string& e) {
      --t_depth;
      gmsh_mutex().unlock();
      throw std::runtime_error("gmsh::initialize failed: " + e);
    }
  }
  try {
    std::vector<std::string> log;
    gmsh::logger::get(log);
    log_start_ = log.size();
    gmsh::model::add("tearlab_meshing_" + std::to_string(t_depth));
  } catch (const std::string& e) {
    if (--t_depth == 0) gmsh::finalize();
    gmsh_mutex().unlock();
    throw std::runtime_error("gmsh: cannot add a model: " + e);
  }
}

GmshSession::~GmshSession() {
  try {
    gmsh::model::remove();
    if (--t_depth == 0) {
      gmsh::logger::stop();
      gmsh::finalize();
    }
  } catch (...) {
    // A destructor must not throw; gmsh's state is reset by the next initialize anyway.
  }
  gmsh_mutex().unlock();
}

std::string GmshSession::logged_errors() const {
  std::string out;
  try {
    std::vector<std::string> log;
    gmsh::logger::get(log);
    for (std::size_t i = std::min(log_start_, log.size()); i < log.size(); ++i) {
      const std::string& line = log[i];
      if (line.rfind("Error", 0) == 0) {
        if (!out.empty()) out += "; ";
        out += line;
      }
    }
  } catch (...) {
  }
  return out;
}

void GmshSession::reset_parser() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path file = fs::temp_directory_path(ec) /
                        ("tearlab_meshing_reset_" + std::to_string(::getpid()) + ".geo");
  {
    std::ofstream f(file);
    f << "// empty file used to reset the gmsh parser\n";
    if (!f.good()) return;  // cannot write a temporary file: nothing to do
  }
  for (int i = 0; i < 256; ++i) {
    try {
      gmsh::merge(file.string());
      break;
    } catch (const std::string&) {
      // one stale token consumed; try again
    }
  }
  fs::remove(file, ec);
  try {  // errors of the reset parses are not the caller's
    std::vector<std::string> log;
    gmsh::logger::get(log);
    log_start_ = log.size();
  } catch (...) {
  }
}

void GmshSession::run(const std::string& context, const std::function<void()>& f) const {
  try {
    f();
  } catch (const std::string& e) {
    std::string msg = context + ": gmsh error: " + e;
    const std::string logged = logged_errors();
    if (!logged.empty() && logged.find(e) == std::string::npos) msg += " [" + logged + "]";
    throw std::runtime_error(msg);
  }
}

}  // namespace tearlab::meshing::detail
