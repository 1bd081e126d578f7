#pragma once
// Scoped use of the gmsh 4.8 C++ API.
//
// gmsh keeps one global state per process. A GmshSession
//   - takes a process-wide mutex (gmsh is not thread-safe; concurrent callers are serialised),
//   - calls gmsh::initialize(0, nullptr, false) (no argv, no config files) unless a session of
//     this module is already open in this thread (nesting is allowed and re-uses it),
//   - sets General.Terminal = 0 (gmsh prints nothing) and starts the gmsh logger so that error
//     messages can be quoted in exceptions,
//   - adds a fresh, empty model,
// and on destruction calls gmsh::finalize() (outermost session only). Every public function of
// this module that needs gmsh opens its own session, so they can be called repeatedly and in
// any order. Do not hold a gmsh session of your own while calling them: finalize would end it.
//
// gmsh 4.8 reports API errors by throwing std::string; run() converts those to
// std::runtime_error carrying a context string and the last logged gmsh errors.

#include <cstddef>
#include <functional>
#include <string>

namespace tearlab::meshing::detail {

class GmshSession {
 public:
  GmshSession();
  ~GmshSession();
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;

  // Error lines ("Error: ...") logged by gmsh since the session opened, joined by "; ".
  std::string logged_errors() const;

  // Brings gmsh's .geo parser back to a clean state. gmsh 4.8 throws from inside its parser on
  // a syntax error and leaves the parser with stale input (the rest of the failed statement),
  // which survives gmsh::finalize/initialize: the next parse then fails with a bogus syntax
  // error, one stale token per failed parse (observed). This merges an empty .geo file (a
  // temporary file) until it parses cleanly, at most 256 times. Call it before reading a user's
  // file. (gmsh::open is not used at all: after such an exception it also stays locked, logging
  // "I'm busy! Ask me that later..." and ignoring every later open; gmsh::merge is not locked.)
  void reset_parser();

  // Runs f(); a std::string thrown by gmsh becomes std::runtime_error(context + ": " + message).
  void run(const std::string& context, const std::function<void()>& f) const;

 private:
  std::size_t log_start_ = 0;  // logger lines present before this session
};

}  // namespace tearlab::meshing::detail
