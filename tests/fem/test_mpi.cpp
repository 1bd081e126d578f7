// Serial and distributed solves agree: the Sze et al. (2004) cantilever under end shear, solved on
// PETSC_COMM_WORLD (all ranks of the mpiexec this test runs under, 2 in ctest) and on
// PETSC_COMM_SELF (each rank alone) in the same process; tip displacements within solver
// tolerance.
#include <gtest/gtest.h>

#include <petscsys.h>

#include "fem/shell_solver.hpp"
#include "strip_mesh.hpp"

using namespace tearlab::fem;

namespace {
Eigen::Vector3d solve_tip(bool distributed, int* ranks, int* newton) {
  ShellParams p;
  p.material = J2Material{1.2e6, 0.0, std::numeric_limits<double>::infinity()};
  p.thickness = 0.1;
  std::vector<Support> sup{{"x0", SupportKind::Clamped, {}, 0.0, {true, true, true}}};
  std::vector<Load> loads{{LoadKind::PointForce, "x1", Eigen::Vector3d(0, 0, 4.0), 0.0}};
  ShellModel model(tearlab::fem::testing::strip_mesh(10, 1, 40, 2), p, sup, loads);
  ShellSolverOptions o;
  o.distributed = distributed;
  o.newton.atol = 1e-10;
  o.newton.rtol = 1e-12;
  ShellSolver solver(model, o);
  *newton = 0;
  for (int k = 1; k <= 5; ++k) {
    const StepReport r = solver.advance(0.2 * k, 0.05);
    EXPECT_TRUE(r.converged) << r.message;
    *newton += r.newton_iterations;
  }
  *ranks = solver.newton().size();
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  for (int v : model.mesh().groups.at("x1")) u += solver.x().segment<3>(3 * v) - model.mesh().X.col(v);
  return u / model.mesh().groups.at("x1").size();
}
}  // namespace

TEST(FemMpi, SerialAndDistributedSolvesAgree) {
  int ranks_world = 0, ranks_self = 0, it_world = 0, it_self = 0;
  const Eigen::Vector3d uw = solve_tip(true, &ranks_world, &it_world);
  const Eigen::Vector3d us = solve_tip(false, &ranks_self, &it_self);
  int rank = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  if (rank == 0)
    std::printf("ranks %d: tip (%.10f, %.10f) in %d Newton iterations; serial: (%.10f, %.10f) in %d\n", ranks_world,
                uw.x(), uw.z(), it_world, us.x(), us.z(), it_self);
  EXPECT_EQ(ranks_self, 1);
  EXPECT_NEAR(uw.z(), 6.70, 0.02);
  EXPECT_LT((uw - us).norm(), 1e-7 * us.norm());
}
