// Brittle toughness of the lattice from a steady out-of-plane trouser tear.
//
// A strip (x in [0, L], y in [-W/2, W/2]) with a slit along y = 0 from x = 0, clamped at x = L and
// along its lateral edges ahead of the slit, has its two legs
// pulled apart along z: the sites of the edge x = 0 on the leg y > 0 are moved by +delta/2, those
// on y < 0 by -delta/2, slowly, with damping. Once the tear runs steadily, the toughness is the
// paper's definition, Gamma = (energy of broken bonds + plastic dissipation) per crack area
// (PRL 107, 245502: "Gamma is the sum of energy of broken elements and plastic dissipation per
// unit area of crack extension"), measured over the steady part as
//   Gamma = d(E_fracture) / (h d a),   a = crack tip position (largest x of a broken bond).
// The paper's estimate for the brittle lattice is Gamma ~ E h gamma_s^2; the ratio is reported.
#include <gtest/gtest.h>

#include <cmath>

#include "lattice/dynamics.hpp"
#include "meshing/random_lattice.hpp"

using namespace tearlab;
using namespace tearlab::lattice;

TEST(Toughness, SteadyBrittleTrouserTear) {
  meshing::SheetGeometry g;
  g.length = 70;
  g.width = 24;
  g.notch_length = 15;
  g.notch_width = 0;  // a slit
  const meshing::Lattice lat = meshing::make_random_lattice(g, 1.0, 3);
  SheetMaterial mat;
  mat.yield_strain = std::numeric_limits<double>::infinity();
  mat.fracture_strain = 0.4;
  Model m = build_model(lat, mat, meshing::edge::X1);  // far end clamped
  apply_imperfection(m, 0.02, 3);
  // the lateral edges of the uncut part are clamped too, so the ligament cannot twist away and
  // the legs peel off along y = 0
  for (int k = 0; k < m.n; ++k)
    if ((m.edge_flags[static_cast<std::size_t>(k)] & (meshing::edge::Y0 | meshing::edge::Y1)) &&
        m.X_ref(0, k) > g.notch_length + 2)
      m.fixed[static_cast<std::size_t>(k)] = 1;
  std::vector<int> up, down;
  for (int k = 0; k < m.n; ++k) {
    if (!(m.edge_flags[static_cast<std::size_t>(k)] & meshing::edge::X0)) continue;
    m.fixed[static_cast<std::size_t>(k)] = 1;
    (m.X(1, k) > 0 ? up : down).push_back(k);
  }
  DynamicsParams p;
  p.damping = 0.02;
  p.k_rep = 1;
  p.dt = 0.5 * critical_time_step(m, 6);
  Dynamics d(m, p);
  const double speed = 0.02;  // of each leg end
  const double h = 1;
  double a0 = -1, e0 = 0, a_end = 0, e_end = 0;
  double crack_tip = g.notch_length;
  const double pull = 100;
  const int steps = static_cast<int>(pull / (2 * speed * p.dt));
  for (int s = 0; s < steps; ++s) {
    const double dz = speed * p.dt;
    for (int k : up) d.model().X(2, k) += dz;
    for (int k : down) d.model().X(2, k) -= dz;
    d.step();
    for (const BreakEvent& e : d.take_breaks()) {
      const BondRecord& b = m.bonds[static_cast<std::size_t>(e.bond)];
      crack_tip = std::max(crack_tip, 0.5 * (m.X_ref(0, b.i) + m.X_ref(0, b.j)));
    }
    const EnergyBudget bud = d.budget();
    // window: tip between 20h and 36h (the tear arrests near 38h, where the peeled legs meet the
    // clamped lateral edges' influence)
    if (a0 < 0 && crack_tip > 20) {
      a0 = crack_tip;
      e0 = bud.fracture + bud.plastic;
    }
    if (crack_tip <= 36) {
      a_end = crack_tip;
      e_end = bud.fracture + bud.plastic;
    }
  }
  ASSERT_GT(a0, 0) << "the tear never ran; tip at " << crack_tip;
  ASSERT_GT(a_end - a0, 12) << "the tear did not run steadily through the window";
  const double gamma = (e_end - e0) / (h * (a_end - a0));
  const double ratio = gamma / (mat.E * h * mat.fracture_strain * mat.fracture_strain);
  RecordProperty("Gamma_over_Eh", std::to_string(gamma));
  RecordProperty("Gamma_over_Eh_gamma_s2", std::to_string(ratio));
  std::printf("brittle toughness: Gamma/(E h) = %.4f, Gamma/(E h gamma_s^2) = %.3f (crack %.1f -> %.1f h)\n", gamma,
              ratio, a0, a_end);
  // The paper's estimate is an order of magnitude (Gamma/Eh ~ 1e-1); the one-row Griffith bound
  // for central springs is 0.87 gamma_s^2 a/h. Assert the order of magnitude only.
  EXPECT_GT(ratio, 0.2);
  EXPECT_LT(ratio, 5.0);
}
