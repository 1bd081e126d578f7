#pragma once
// tearlab::validation — the cases of `tearlab validate`: the PRL's experiments (Tallinen &
// Mahadevan, PRL 107, 245502 (2011)) as runs of three base scenario files in validation/cases/
// with --set overrides. Every case is run by each solver (lattice, fem).
//
// Experiments and cases (γ_s = 0.4; r = (σ_y/E)/γ_s, r = inf: brittle, yield_strain = inf):
//   cylinder (Fig. 2): validation/cases/cylinder.toml; tool diameter D, yield ratio r; sheet
//     clamped along its long edges, slit on the short edge x = 0:
//       quick: L = 120 h, W = max(40 h, 3.2 D), tool speed 0.04 c
//       full : L = max(160 h, 12.8 D), W = max(50 h, 3.2 D), tool speed 0.02 c (the paper's
//              aspect ratio 1280 : 320 at D = 100; D = 25 gives scenarios/*_cylinder_small.toml)
//       slit 1.5 D long (>= 10 h), tool start x = -(D/2 + 1), travel L - 2.8 D.
//     Morphology cases at D_m (quick 12 h, full 25 h): r = inf (Fig. 2a), 1/4 (2b), 1/40 (2c).
//     Phase diagram (Fig. 2d) and transition: all cylinder cases, the grid
//       quick: D ∈ {6, 12} h × r ∈ {1, 1/4}
//       full : D ∈ {6, 12, 25, 50} h × r ∈ {inf, 1, 1/2, 1/4, 1/10, 1/40}
//     PlanOptions can replace the grid's columns and rows (tearlab validate --phase-D, --phase-ratio)
//     and repeat every cylinder case on sheet seeds 2..N (--seeds N: case ids <id>_seed<k>, with
//     sheet.seed=k; seed 1 is the case itself). A column D is refused when the tool would run
//     less than 4 D past the slit's tip (L - 1 - 2.8 D - max(10, 1.5 D) < 4 D: the quick plan's
//     D <= 14 h, the full plan's any D).
//   blade (Fig. 3): validation/cases/blade.toml, σ_y/E = γ_s/20, blade tilted 45° over a substrate,
//     notch as wide as the blade; widths quick {10, 15} h (sheet 120 h × 50 h, travel 70 h),
//     full {10, 15, 20, 30} h (sheet 240 h × 100 h, notch 20 h, travel 180 h, speed 0.02 c).
//   cone (Fig. 4): validation/cases/cone.toml, frictionless 45° cone, clamped sheet;
//     r = 1/20 (four petals) and r = inf (brittle perforation force F = 5.66 Γ h);
//     quick 60 h × 60 h, travel 25 h; full 100 h × 100 h, travel 40 h, speed 0.02 c.
// Golden cases (quick plan only; validation/reference/<id>.<solver>.ref): the three cylinder
// morphology cases, the straight-crack cell D = 6 h, r = 1, the 15 h blade and the ductile cone.
//
// The paper's expectation for a cylinder case (Fig. 2d and text): "straight" for D <= 10 h;
// otherwise "oscillatory" (one crack) for r >= 1/2, "concertina" for r <= 1/20 (Fig. 2c at
// r = 1/40), "two_crack_tongue" in between (Fig. 2b at r = 1/4).

#include <limits>
#include <string>
#include <vector>

#include "validation/morphology.hpp"

namespace tearlab::validation {

enum class CaseKind { cylinder, blade, cone };

struct CaseSpec {
  std::string id;                 ///< unique, used for directories and reference files
  CaseKind kind = CaseKind::cylinder;
  std::string scenario;           ///< base file, relative to the source tree (validation/cases/...)
  std::vector<std::string> sets;  ///< --set overrides, "section.key=value"
  double D = 0.0;                 ///< cylinder diameter or blade width [h] (0 for a cone)
  double yield_ratio = std::numeric_limits<double>::infinity();  ///< r = (σ_y/E)/γ_s
  bool morphology_case = false;   ///< one of the Fig. 2a–c / 3 / 4 morphology cases
  bool phase_cell = false;        ///< a cell of the phase-diagram grid
  bool golden = false;            ///< has golden reference files
  int seed = 1;                   ///< sheet.seed of the run (copies for PlanOptions::seeds)
  std::string paper_morphology;   ///< the label the paper expects ("" when it says nothing)
  std::string title;              ///< one line for the report
};

struct Plan {
  bool quick = false;
  double fracture_strain = 0.4;     ///< γ_s of every case
  double morphology_D = 0.0;        ///< D_m
  std::vector<double> phase_D;      ///< grid columns [h]
  std::vector<double> phase_ratio;  ///< grid rows r
  std::vector<double> blade_widths; ///< [h]
  int seeds = 1;                    ///< sheet seeds of every cylinder case
  std::vector<CaseSpec> cases;
};

/// What a user may change in the plan (tearlab validate's options of the same names).
struct PlanOptions {
  int seeds = 1;                    ///< --seeds: every cylinder case on sheet seeds 1..seeds (1..10)
  std::vector<double> phase_D;      ///< --phase-D: the grid's columns [h] (empty: the plan's)
  std::vector<double> phase_ratio;  ///< --phase-ratio: the grid's rows r (inf: brittle; empty: the plan's)
};

/// The plan above. Throws io::SpecError naming the option ("--seeds", "--phase-D",
/// "--phase-ratio") for a value out of range.
Plan validation_plan(bool quick, const PlanOptions& options = {});

/// The tool's run past the slit's tip of a cylinder case of diameter D [h] in this plan [h].
double cylinder_crack_run(double D, bool quick);

/// Whether `id` names the case `c` or one of its seed copies (<id>_seed<k>).
bool case_matches(const CaseSpec& c, const std::string& id);

/// The paper's expected morphology of a cylinder case (rule above).
Morphology paper_cylinder_morphology(double D, double yield_ratio);

/// "inf", "1", "0.25", ...: r as used in case ids and tables.
std::string ratio_text(double r);

}  // namespace tearlab::validation
