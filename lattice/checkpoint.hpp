#pragma once
// Checkpoint and restart of lattice runs (OUT/checkpoint.bin, `tearlab resume OUT`).
//
// A checkpoint holds every piece of state that the rest of a trajectory depends on, so that a
// run restarted from it continues BITWISE identically to the uninterrupted run with the same
// number of OpenMP threads (the force kernels are deterministic per thread count,
// lattice/forces.hpp):
//   * the Model's mutable state: X, V, W (3 x N), Q (4 x N), the fixed flags, every field of
//     every bond, the reduced repulsion ranges (sorted by key); R is recomputed from Q;
//   * the Dynamics state (DynamicsState: time, step count, F, T, contact histories, exclusion
//     list, the Verlet list's pairs in order with its reference positions and rebuild count,
//     tool and substrate reactions, the last force summary, energy accumulators, pending
//     breaks);
//   * the loop state of the solver driver (RunLoopState: next history/frame/checkpoint marks,
//     bond update counter).
// Constant data (reference positions, masses, bond topology) are rebuilt from the scenario; a
// fingerprint of them is stored and compared, so a checkpoint never silently continues on a
// different lattice.
//
// File format (native byte order, little-endian on every supported machine; version 1):
//   char[16]  magic "TEARLAB-LATCKPT\0"
//   u32       byte-order mark 0x01020304, u32 format version
//   u64       size of the whole file in bytes (a truncated file is recognised as such)
//   u64       scenario hash (checkpoint_hash() of the resolved scenario TOML text)
//   u64       reference fingerprint (reference_fingerprint() of the model)
//   i64 sites, i64 bonds, i64 steps, f64 time, f64 dt, i32 OpenMP threads of the writer
//   payload   tagged sections "MODL", "DYNA", "LOOP" (u32 tags), each field in a fixed order;
//             every array is a u64 element count followed by its raw elements
//   u32       tag "END " and u64 checksum (FNV-1a 64 of every byte before it, the size field
//             counted as zeros)
// Writing is atomic: the bytes go to .checkpoint.bin.tmp.<pid>.<n> in the same directory,
// which is fsync(2)ed, renamed over the target and the directory fsync(2)ed (io/json_summary.hpp
// describes the contract; remove_atomic_temp_files() removes leftovers of a kill).
//
// Size: about 210 bytes per bond, 225 per site and 8 per neighbour pair (the paper's
// 1280 h x 320 h sheet: ~0.4 GB).

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "lattice/dynamics.hpp"

namespace tearlab::lattice {

inline constexpr std::uint32_t kCheckpointVersion = 1;

/// Loop state of the solver driver (run_lattice) at a step boundary.
struct RunLoopState {
  double next_history = 0;     ///< tool travel at which the next history row is due [h]
  double next_frame = 0;       ///< tool travel at which the next VTK frame is due [h]
  double next_checkpoint = 0;  ///< tool travel of the next periodic checkpoint [h] (+inf: none)
  std::int64_t intact_bond_updates = 0;  ///< bond updates so far (bond update rate of the summary)
};

/// The header of a checkpoint file.
struct CheckpointInfo {
  std::uint32_t version = 0;
  std::uint64_t scenario_hash = 0;
  std::uint64_t reference_fingerprint = 0;
  std::int64_t sites = 0, bonds = 0, steps = 0;
  double time = 0;  ///< simulated time of the checkpoint [h/c]
  double dt = 0;    ///< time step of the run
  int threads = 0;  ///< OpenMP threads of the run that wrote it
};

/// A checkpoint that cannot be used: unreadable, truncated, corrupt, of another format version,
/// or written for another scenario or lattice. what() is "<path>: <reason>"; reason() the part
/// after the path.
class CheckpointError : public std::runtime_error {
 public:
  CheckpointError(const std::filesystem::path& path, const std::string& reason);
  const std::filesystem::path& path() const { return path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::filesystem::path path_;
  std::string reason_;
};

/// 64-bit FNV-1a hash of `bytes` (offset basis 14695981039346656037, prime 1099511628211):
/// the scenario hash of a checkpoint is checkpoint_hash(text of scenario.resolved.toml).
std::uint64_t checkpoint_hash(std::string_view bytes);

/// Fingerprint of the constant part of a model (FNV-1a 64 over n, X_ref, mass, inertia, fixed
/// flags and each bond's i, j, L0_ref, k_n, k_s, k_b, k_t, M_p, n0): equal for models built by
/// the same code from the same scenario.
std::uint64_t reference_fingerprint(const Model& m);

/// Writes the state of `dyn` (its Model included) and `loop` to `path` atomically (see the file
/// comment), fsync(2)ing file and directory when `sync`. Throws std::runtime_error naming `path`
/// and the failing system call when writing fails (an earlier file at `path` is then intact).
void write_checkpoint(const std::filesystem::path& path, std::uint64_t scenario_hash, const Dynamics& dyn,
                      const RunLoopState& loop, bool sync = true);

/// Reads only the header of `path`. Throws CheckpointError (missing file, not a checkpoint,
/// other byte order or version).
CheckpointInfo read_checkpoint_info(const std::filesystem::path& path);

/// Reads the whole file and checks its header (magic, byte order, version) and its checksum,
/// without a model: a truncated or corrupt file is found before anything is set up. Throws
/// CheckpointError.
CheckpointInfo verify_checkpoint(const std::filesystem::path& path);

/// Restores `dyn` (and its Model) and `loop` from `path`. `dyn` must have been built from the
/// same scenario (model_from_scenario, dynamics_from_scenario); the whole file is read and
/// verified (magic, version, scenario hash against `scenario_hash`, site and bond counts, the
/// reference fingerprint, the time step, the checksum) before anything is changed. Throws
/// CheckpointError naming the file and the first mismatch; `dyn` and `loop` are then unchanged.
CheckpointInfo load_checkpoint(const std::filesystem::path& path, std::uint64_t scenario_hash, Dynamics& dyn,
                               RunLoopState& loop);

}  // namespace tearlab::lattice
