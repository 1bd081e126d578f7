// Cuts made before the run (sheet.cuts, lattice::cut_bonds): no bond crosses a cut, the others
// stay, the cut's faces start without load, and a sheet cut through flies apart without a break.
#include <gtest/gtest.h>

#include <limits>

#include "lattice/dynamics.hpp"
#include "meshing/random_lattice.hpp"

using namespace tearlab;
using namespace tearlab::lattice;

namespace {

Model sheet(double L, double W, std::uint64_t seed) {
  meshing::SheetGeometry g;
  g.length = L;
  g.width = W;
  const meshing::Lattice lat = meshing::make_random_lattice(g, 1.0, seed);
  SheetMaterial mat;
  mat.yield_strain = std::numeric_limits<double>::infinity();
  mat.fracture_strain = 0.4;
  Model m = build_model(lat, mat, 0);
  apply_imperfection(m, 0.02, seed);
  return m;
}

}  // namespace

TEST(LatticeCuts, NoBondCrossesACutAndTheOthersStay) {
  Model m = sheet(30, 20, 2);
  const std::vector<BondRecord> before = m.bonds;
  // a cut across the whole width at x = 15.3, and a short oblique one ending inside the sheet
  const std::vector<Cut> cuts = {{15.3, -11, 15.3, 11}, {4, -3, 9, 2}};
  const std::size_t removed = cut_bonds(m, cuts);
  ASSERT_EQ(before.size() - m.bonds.size(), removed);
  // the full cut removes about one bond per h of cut and more (a random lattice, 6 bonds a site)
  EXPECT_GT(removed, 20u);
  EXPECT_TRUE(bonds_in_owner_order(m.bonds));
  std::size_t crossing_before = 0;
  for (const BondRecord& b : before) {
    const double xi = m.X_ref(0, b.i), xj = m.X_ref(0, b.j);
    if ((xi - 15.3) * (xj - 15.3) < 0) ++crossing_before;
  }
  std::size_t crossing_after = 0, oblique_after = 0;
  for (const BondRecord& b : m.bonds) {
    const double xi = m.X_ref(0, b.i), xj = m.X_ref(0, b.j);
    if ((xi - 15.3) * (xj - 15.3) < 0) ++crossing_after;
    // the oblique cut's line y = x - 7 between x = 4 and 9: a bond whose midpoint lies within
    // 0.05 h of it and spans it crosses it
    const double si = m.X_ref(1, b.i) - (xi - 7), sj = m.X_ref(1, b.j) - (xj - 7);
    const double xm = 0.5 * (xi + xj);
    if (si * sj < 0 && xm > 4.5 && xm < 8.5) ++oblique_after;
  }
  EXPECT_GT(crossing_before, 15u);
  EXPECT_EQ(crossing_after, 0u);
  EXPECT_EQ(oblique_after, 0u);
  // every bond kept is one of those before, in the same order
  std::size_t k = 0;
  for (const BondRecord& b : before)
    if (k < m.bonds.size() && m.bonds[k].i == b.i && m.bonds[k].j == b.j) ++k;
  EXPECT_EQ(k, m.bonds.size());
}

TEST(LatticeCuts, ASheetCutThroughStartsUnloadedAndFliesApartWithoutABreak) {
  Model m = sheet(30, 12, 3);
  cut_bonds(m, {{15.3, -7, 15.3, 7}});
  for (int k = 0; k < m.n; ++k) m.V(0, k) = m.X(0, k) < 15.3 ? -0.02 : 0.02;
  DynamicsParams p;
  p.damping = 0;
  p.k_rep = 1;
  p.dt = 0.5 * critical_time_step(m, 6 * p.k_rep);
  Dynamics d(m, p);
  const EnergyBudget b0 = d.budget();
  EXPECT_LT(b0.repulsion, 1e-12) << "the cut's faces start in contact under load";
  EXPECT_LT(b0.elastic.total(), 1e-12);
  d.advance(2000);
  EXPECT_EQ(d.broken_count(), 0);
  // the halves have separated: no site of one is within h of a site of the other
  double gap = std::numeric_limits<double>::infinity();
  for (int i = 0; i < m.n; ++i)
    for (int j = 0; j < m.n; ++j)
      if (m.X_ref(0, i) < 15.3 && m.X_ref(0, j) > 15.3) gap = std::min(gap, (m.X.col(i) - m.X.col(j)).norm());
  EXPECT_GT(gap, 1.0);
  const EnergyBudget b = d.budget();
  EXPECT_LT(b.elastic.total() + b.repulsion, 1e-3 * b0.kinetic);  // rigid flight: nothing stored
}
