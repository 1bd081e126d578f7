#pragma once
// tearlab::io — whole-file atomic writes and the run summary (OUT/summary.json).
//
// Every tearlab run writes one directory layout, for both solvers:
//   OUT/scenario.resolved.toml   the scenario after defaults and validation (atomic_write_file)
//   OUT/log.txt                  timestamped run log                         (io/run_log.hpp)
//   OUT/series.pvd               ParaView time-series index                   (io/vtk_writer.hpp)
//   OUT/frames/series_NNNNNN.vtu one VTK unstructured grid per output frame   (io/vtk_writer.hpp)
//   OUT/history.csv              one row per history sample                   (io/csv_writer.hpp)
//   OUT/crack_path.csv           crack-tip samples                            (io/csv_writer.hpp)
//   OUT/summary.json             final scalars of the run                     (this header)
//
// Crash-safety contract of the whole-file writers (atomic_write_file and everything built on it:
// write_json_summary, write_vtu, the .pvd index): after a `kill -9` at any moment the target path
// holds either its previous complete content or the new complete content, never a mix. The
// bytes are first written to a temporary file in the same directory, named
//   .<filename>.tmp.<pid>.<counter>
// and then rename(2)d over the target, which POSIX makes atomic within one file system. A kill
// between the two steps leaves such a temporary file behind; remove_atomic_temp_files() deletes
// those leftovers (PvdSeries::reopen does so for the frame directory).
// With `sync = true` the file is fsync(2)ed before the rename and the directory after it, which
// extends the guarantee from process kills to power loss at the cost of a few milliseconds.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace tearlab::io {

/// Write `bytes` to `path` atomically: temp file in the same directory, optional fsync, rename.
/// The parent directory must exist (it is not created). File mode 0666 minus the umask.
/// Throws std::runtime_error whose message names `path` and the failing system call with
/// strerror(errno) when any step fails; the temporary file is removed in that case.
void atomic_write_file(const std::filesystem::path& path, std::string_view bytes, bool sync = false);

/// The same contract for a writer that makes the file itself: `write_temporary` is called with
/// the temporary path (in the directory of `path`) and must create and fill that file (e.g. a
/// library's writer given a file name); then it is fsync'ed when `sync`, renamed onto `path` and
/// the directory fsync'ed. An exception from `write_temporary` (or a failing step) removes the
/// temporary file and propagates. Saves holding the whole file in memory.
void atomic_write_file_with(const std::filesystem::path& path,
                            const std::function<void(const std::filesystem::path&)>& write_temporary,
                            bool sync = false);

/// Remove leftovers of interrupted atomic writes in `dir` (not recursive): regular files named
/// `.<prefix>*.tmp.<digits>.<digits>`. With an empty prefix every such file goes. Returns the
/// number of files removed; a missing directory removes nothing. Only call this when no other
/// process is writing into `dir`.
std::size_t remove_atomic_temp_files(const std::filesystem::path& dir, std::string_view prefix = "");

/// Read a whole file into a string (binary). Throws std::runtime_error naming `path` on failure.
std::string read_file_bytes(const std::filesystem::path& path);

/// Write `summary` to `path` (normally OUT/summary.json) atomically, pretty printed with an
/// indent of 2 spaces and a trailing newline. Keys appear in nlohmann::json's order (sorted for
/// nlohmann::json objects). Non-finite doubles (NaN, ±inf) are written as `null`, as JSON has no
/// literal for them. Throws std::runtime_error naming the path on failure.
void write_json_summary(const std::filesystem::path& path, const nlohmann::json& summary,
                        bool sync = false);

/// Parse a JSON file (e.g. a summary.json written above). Throws std::runtime_error naming the
/// path when the file cannot be read or is not valid JSON.
nlohmann::json read_json_file(const std::filesystem::path& path);

}  // namespace tearlab::io
