// FEM performance: time per Newton iteration, time to solution and assembly throughput for one
// geometrically nonlinear benchmark (the Sze, Liu & Lo (2004) cantilever under end shear, P = 4,
// 20 load steps) at three mesh sizes; run serially and under mpiexec -n 2.
//
//   build/bench/bench_fem [--out FILE]                    # serial
//   mpiexec -n 2 build/bench/bench_fem --out bench_fem_2.json
//
// Prints one line per mesh and writes the figures as JSON (rank 0).
#include <petscsys.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>

#include "fem/shell_solver.hpp"
#include "../tests/fem/strip_mesh.hpp"

using namespace tearlab::fem;

int main(int argc, char** argv) {
  if (PetscInitialize(&argc, &argv, nullptr, nullptr) != 0) return 1;
  std::string out;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--out") out = argv[i + 1];
  int rank = 0, size = 1;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  std::string json = "{\"benchmark\": \"Sze 2004 cantilever, end shear P = 4, 20 steps\", \"ranks\": " +
                     std::to_string(size) + ", \"meshes\": [";
  const int meshes[3][2] = {{20, 2}, {40, 4}, {80, 8}};
  for (int m = 0; m < 3; ++m) {
    ShellParams p;
    p.material = J2Material{1.2e6, 0.0, std::numeric_limits<double>::infinity()};
    p.thickness = 0.1;
    std::vector<Support> sup{{"x0", SupportKind::Clamped, {}, 0.0, {true, true, true}}};
    std::vector<Load> loads{{LoadKind::PointForce, "x1", Eigen::Vector3d(0, 0, 4.0), 0.0}};
    ShellModel model(tearlab::fem::testing::strip_mesh(10, 1, meshes[m][0], meshes[m][1]), p, sup, loads);
    ShellSolverOptions o;
    o.distributed = true;
    o.newton.atol = 1e-9;
    o.newton.rtol = 1e-10;
    ShellSolver solver(model, o);
    const auto t0 = std::chrono::steady_clock::now();
    int newton = 0;
    double assembly = 0, solve = 0;
    for (int k = 1; k <= 20; ++k) {
      const StepReport r = solver.advance(0.05 * k, 0.05);
      newton += r.newton_iterations;
      assembly += r.assembly_s;
      solve += r.solve_s;
      if (!r.converged) {
        if (rank == 0) std::fprintf(stderr, "bench_fem: %s\n", r.message.c_str());
        PetscFinalize();
        return 1;
      }
    }
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double W = 0;
    for (int v : model.mesh().groups.at("x1")) W += solver.x()[3 * v + 2] - model.mesh().X(2, v);
    W /= model.mesh().groups.at("x1").size();
    // assembly = residual + Hessian evaluations; one of each per iteration (plus line-search
    // residuals), so dofs * iterations / assembly time is a lower bound on the assembly rate
    const double dofs_per_s = static_cast<double>(model.dofs()) * newton / assembly;
    if (rank == 0) {
      std::printf("mesh %2dx%d: %5d DOFs, %3d Newton iterations, %.4f s per iteration, time to solution %.3f s "
                  "(assembly %.3f s, linear solves %.3f s), assembly %.3g DOF/s, W = %.4f (Sze 6.698), ranks %d\n",
                  meshes[m][0], meshes[m][1], model.dofs(), newton, total / newton, total, assembly, solve,
                  dofs_per_s, W, size);
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "%s{\"nx\": %d, \"ny\": %d, \"dofs\": %d, \"newton_iterations\": %d, \"s_per_iteration\": %.6g, "
                    "\"time_to_solution_s\": %.6g, \"assembly_s\": %.6g, \"linear_solve_s\": %.6g, "
                    "\"assembly_dofs_per_s\": %.6g, \"tip_W\": %.6g}",
                    m ? ", " : "", meshes[m][0], meshes[m][1], model.dofs(), newton, total / newton, total, assembly,
                    solve, dofs_per_s, W);
      json += buf;
    }
  }
  json += "]}\n";
  if (rank == 0 && !out.empty()) std::ofstream(out) << json;
  PetscFinalize();
  return 0;
}
