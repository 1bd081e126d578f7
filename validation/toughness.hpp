#pragma once
// tearlab::validation — the tearing toughness that both solvers measure the same way: a steady
// out-of-plane trouser tear.
//
// Specimen (TrouserTear, plain data): a strip x in [0, L], y in [-W/2, W/2] of thickness h, cut by
// a slit along y = 0 from x = 0 to x = slit. The far end x = L is clamped, and so are the lateral
// edges y = +-W/2 for x > slit + clamp_margin, so that the ligament cannot twist away and the legs
// peel off along y = 0. The mouth end x = 0 of each leg is held and moved along z, the leg y > 0
// by +delta/2 and the leg y < 0 by -delta/2, slowly, until the opening delta reaches `opening`.
//
// Samples (TearSample), taken while the opening grows: the opening delta, the crack tip a (the
// largest reference x of a broken bond or a deleted element), the work W of the pull on the two
// leg ends, and the book's fracture and plastic dissipation.
//
// Toughness (steady_toughness), over the window where the tip runs from window_from to window_to
// (the first sample with a > window_from and the last with a <= window_to, as
// tests/lattice/test_toughness.cpp has always done):
//   Gamma_work = (W_end - W_0) / (h (a_end - a_0))           [E h]
//     the work the pull spends per unit crack area: what a tool feels, whatever the solver does
//     with it (broken bonds or deleted elements, plastic flow, damping of the bursts, the
//     energy a static re-solve releases). For inextensible legs and a steady tear this is
//     Gamma = 2 F / h, F the pulling force (energy balance of the 180-degree trouser tear:
//     the opening grows by 2 da when the tip advances by da).
//     The work includes the growth of the elastic energy stored in the legs, which is not
//     dissipated: the legs of this specimen bend and lengthen as the tip runs.
//   Gamma_dissipated = (D_end - D_0) / (h (a_end - a_0)), D = W - (elastic + kinetic energy
//     stored) = every dissipation of the solver's book: the energy of what broke, plastic work,
//     and what the solver's regularisation of the release takes (the lattice's damping of the
//     bursts, the FEM's energy released at fixed load and its relaxation). This is the
//     toughness the two solvers are compared and calibrated on (validation/toughness.hpp is
//     the rule, apps/toughness.cpp measures it).
//   Gamma_book = ((E_fracture + W_plastic)_end - (...)_0) / (h (a_end - a_0))
//     the paper's definition (PRL 107, 245502: "the sum of energy of broken elements and
//     plastic dissipation per unit area of crack extension"). The two solvers book the
//     energy a deletion releases differently (the lattice into damping, the static FEM into
//     the deleted faces' account), so Gamma_book is reported, not compared.
//   F_mean = mean pulling force over the window's samples, (F_up - F_down)/2 along z.

#include <string>
#include <vector>

namespace tearlab::validation {

struct TrouserTear {
  double length = 70, width = 24, slit = 15;  ///< [h]
  double clamp_margin = 2;                    ///< lateral edges clamped for x > slit + margin [h]
  bool ends_slide = true;                     ///< leg ends held along z only (free in x, y)
  double path_halfwidth = 1;                  ///< FEM: faces with |y_c| < this x element size may fail (0: all)
  double opening = 100;                       ///< final opening delta [h]
  double window_from = 20, window_to = 36;    ///< tip positions of the steady window [h]
};

struct TearSample {
  double opening = 0, tip = 0, work = 0, fracture = 0, plastic = 0, dissipated = 0, force = 0;
};

struct ToughnessFit {
  bool ok = false;
  std::string message;  ///< why not, when !ok
  double gamma_work = 0, gamma_dissipated = 0, gamma_book = 0, force_mean = 0;
  double tip_from = 0, tip_to = 0, opening_from = 0, opening_to = 0;
  int samples = 0;  ///< samples in the window
};

/// Gamma from the samples (in opening order) over the window; ok = false when the tip never
/// passed window_from or ran less than half the window (the tear did not run steadily).
ToughnessFit steady_toughness(const std::vector<TearSample>& s, const TrouserTear& t, double h);

}  // namespace tearlab::validation
