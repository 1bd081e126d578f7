#pragma once
// Checkpoint and restart of FEM runs (OUT/checkpoint.bin, `tearlab resume OUT`).
//
// A checkpoint is taken at a step boundary: after a converged load step and its deletion passes,
// when every output of the step is written. It holds what the rest of the run depends on:
//   * the model's run state (ShellModel::RunState: alive faces, frozen orphan positions, the
//     plastic state of every thickness point);
//   * the solver's committed state (ShellSolverState: x, v, a, the predictor's previous positions
//     and increment, the load factor, the next increment, the energy book, counters, the force on
//     each obstacle);
//   * the driver's loop state (FemLoopState below).
// The friction lag, the obstacle positions and the Newmark predictor are functions of these and
// are recomputed. The same scenario, ranks and PETSc options then give the same sequence of
// solves as the uninterrupted run: the continuation agrees with it to the last digit in serial
// (tests/app/test_fem_resume.cpp) and to solver tolerance in general.
// Constant data (the mesh, its topology and reference data) are rebuilt from the scenario; a
// fingerprint of them is stored and compared.
//
// File format (native byte order; version 1):
//   char[16]  magic "TEARLAB-FEMCKPT\0"
//   u32       byte-order mark 0x01020304, u32 format version
//   u64       size of the whole file in bytes
//   u64       scenario hash (io::fnv1a64 of the resolved scenario TOML text)
//   u64       reference fingerprint (fem_reference_fingerprint())
//   i64 nodes, i64 faces, i64 thickness points per face, i64 load steps, f64 load factor (the
//   tool's travel), i32 MPI ranks of the writer
//   payload   tagged sections "MODL", "SOLV", "LOOP" (u32 tags), fields in a fixed order, arrays
//             as a u64 element count followed by the raw elements
//   u32       tag "END " and u64 checksum (FNV-1a 64 of every byte before it)
// Written by rank 0 only, atomically (io::atomic_write_file: temporary file, fsync, rename);
// read by every rank.

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "fem/shell_model.hpp"
#include "fem/shell_solver.hpp"

namespace tearlab::fem {

inline constexpr std::uint32_t kFemCheckpointVersion = 2;  // 2: the damping and numerical accounts

/// Loop state of the FEM driver (run_fem) at a step boundary.
struct FemLoopState {
  double next_history = 0;     ///< tool travel of the next history row [length]
  double next_frame = 0;       ///< tool travel of the next frame [length]
  double next_checkpoint = 0;  ///< tool travel of the next periodic checkpoint (+inf: none)
  double increment = 0;        ///< the next load increment [length]
  std::int64_t steps = 0, newton_iterations = 0, cutbacks = 0, deleted = 0;
  double assembly_s = 0, solve_s = 0;  ///< accumulated times [s]
};

struct FemCheckpointInfo {
  std::uint32_t version = 0;
  std::uint64_t scenario_hash = 0, reference_fingerprint = 0;
  std::int64_t nodes = 0, faces = 0, points = 0, steps = 0;
  double lambda = 0;  ///< tool travel at the checkpoint [length]
  int ranks = 0;
};

/// A checkpoint that cannot be used. what() is "<path>: <reason>".
class FemCheckpointError : public std::runtime_error {
 public:
  FemCheckpointError(const std::filesystem::path& path, const std::string& reason);
  const std::filesystem::path& path() const { return path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::filesystem::path path_;
  std::string reason_;
};

/// FNV-1a 64 over the reference positions, the faces and the thickness rule of `m`.
std::uint64_t fem_reference_fingerprint(const ShellModel& m);

/// Writes the checkpoint of `m`, `solver` and `loop` to `path` atomically (call on rank 0).
/// Throws std::runtime_error naming the path when writing fails (an earlier file is then intact).
void write_fem_checkpoint(const std::filesystem::path& path, std::uint64_t scenario_hash, const ShellModel& m,
                          const ShellSolver& solver, const FemLoopState& loop, int ranks, bool sync = true);

/// Reads the whole file and checks magic, byte order, version, size and checksum. Throws
/// FemCheckpointError (missing, not an FEM checkpoint, truncated, corrupt).
FemCheckpointInfo verify_fem_checkpoint(const std::filesystem::path& path);

/// Restores `m` (intact, built from the same scenario), `solver` (built on `m` with the same
/// obstacles) and `loop` from `path`, after verifying the file, the scenario hash, the sizes and
/// the reference fingerprint. Throws FemCheckpointError naming the first mismatch; nothing is
/// changed then.
FemCheckpointInfo load_fem_checkpoint(const std::filesystem::path& path, std::uint64_t scenario_hash, ShellModel& m,
                                      ShellSolver& solver, FemLoopState& loop);

}  // namespace tearlab::fem
