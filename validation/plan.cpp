#include "validation/plan.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "io/spec.hpp"

namespace tearlab::validation {

namespace {

std::string num(double v) { return fmt::format("{:g}", v); }

double cylinder_length(double D, bool quick) { return quick ? 120.0 : std::max(160.0, 12.8 * D); }
double cylinder_notch(double D) { return std::max(10.0, 1.5 * D); }

CaseSpec cylinder_case(double D, double r, bool quick, double gamma_s) {
  CaseSpec c;
  c.kind = CaseKind::cylinder;
  c.scenario = "validation/cases/cylinder.toml";
  c.D = D;
  c.yield_ratio = r;
  c.id = fmt::format("cylinder_D{}_r{}", num(D), ratio_text(r));
  const double L = cylinder_length(D, quick);
  const double W = quick ? std::max(40.0, 3.2 * D) : std::max(50.0, 3.2 * D);
  const double notch = cylinder_notch(D);
  c.sets = {"sheet.length=" + num(L),
            "sheet.width=" + num(W),
            "sheet.notch_length=" + num(notch),
            "tool.diameter=" + num(D),
            fmt::format("tool.start=[{},0.0,0.0]", num(-(0.5 * D + 1.0))),
            "tool.travel=" + num(L - 2.8 * D),
            "material.yield_strain=" + (std::isinf(r) ? std::string("inf") : num(r * gamma_s))};
  if (!quick) c.sets.push_back("tool.speed=0.02");
  c.paper_morphology = to_string(paper_cylinder_morphology(D, r));
  c.title = fmt::format("cylinder D = {} h, σ_y/E = {}", num(D),
                        std::isinf(r) ? std::string("inf (brittle)") : fmt::format("{} γ_s", ratio_text(r)));
  return c;
}

CaseSpec blade_case(double w, bool quick, double gamma_s) {
  CaseSpec c;
  c.kind = CaseKind::blade;
  c.scenario = "validation/cases/blade.toml";
  c.D = w;
  c.yield_ratio = 1.0 / 20.0;
  c.id = fmt::format("blade_w{}", num(w));
  // the notch 2 h wider than the blade: its edge sites 1 h from the blade's faces, outside the
  // contact radius (0.5 h); a notch as wide as the blade started every run with the blade
  // overlapping them (docs/results.md, concertina_blade_small)
  c.sets = {"tool.blade_width=" + num(w), "sheet.notch_width=" + num(w + 2),
            "material.yield_strain=" + num(c.yield_ratio * gamma_s)};
  if (!quick)
    for (const char* s : {"sheet.length=240", "sheet.width=100", "sheet.notch_length=20", "tool.start=[16.0,0.0,-1.0]",
                          "tool.travel=180", "tool.speed=0.02"})
      c.sets.emplace_back(s);
  c.paper_morphology = "concertina";
  c.title = fmt::format("blade {} h wide, tilted 45° over a substrate, σ_y/E = γ_s/20", num(w));
  return c;
}

CaseSpec cone_case(double r, bool quick, double gamma_s) {
  CaseSpec c;
  c.kind = CaseKind::cone;
  c.scenario = "validation/cases/cone.toml";
  c.D = 0.0;
  c.yield_ratio = r;
  c.id = fmt::format("cone_r{}", ratio_text(r));
  c.sets = {"material.yield_strain=" + (std::isinf(r) ? std::string("inf") : num(r * gamma_s))};
  if (!quick)
    for (const char* s : {"sheet.length=100", "sheet.width=100", "tool.start=[50.0,0.0,5.0]", "tool.travel=40",
                          "tool.speed=0.02"})
      c.sets.emplace_back(s);
  c.paper_morphology = "petals";
  c.title = std::isinf(r) ? std::string("cone through a brittle sheet (perforation force)")
                          : fmt::format("cone through a ductile sheet, σ_y/E = {} γ_s (four petals)", ratio_text(r));
  return c;
}

}  // namespace

std::string ratio_text(double r) {
  if (std::isinf(r)) return "inf";
  return fmt::format("{:g}", r);
}

Morphology paper_cylinder_morphology(double D, double r) {
  if (D <= 10.0) return Morphology::straight;
  if (r >= 0.5) return Morphology::oscillatory;
  if (r <= 1.0 / 20.0) return Morphology::concertina;
  return Morphology::two_crack_tongue;
}

double cylinder_crack_run(double D, bool quick) {
  // the tool's leading edge ends at x = start + D/2 + travel = L - 1 - 2.8 D
  return cylinder_length(D, quick) - 1.0 - 2.8 * D - cylinder_notch(D);
}

bool case_matches(const CaseSpec& c, const std::string& id) {
  if (c.id == id) return true;
  const std::string copy = id + "_seed";
  return c.seed > 1 && c.id.size() > copy.size() && c.id.compare(0, copy.size(), copy) == 0 &&
         c.id.substr(copy.size()) == std::to_string(c.seed);
}

Plan validation_plan(bool quick, const PlanOptions& o) {
  if (o.seeds < 1 || o.seeds > 10)
    throw io::SpecError("--seeds", 0, "", fmt::format("{} seeds: give 1 to 10", o.seeds));
  for (double D : o.phase_D) {
    if (!(D > 0.0) || !std::isfinite(D))
      throw io::SpecError("--phase-D", 0, "", fmt::format("D = {} h: a diameter must be a positive number", D));
    const double run = cylinder_crack_run(D, quick);
    if (run < 4.0 * D)
      throw io::SpecError(
          "--phase-D", 0, "",
          fmt::format("D = {} h: in the {} plan the tool runs {:.3g} h past the slit's tip, under the 4 D = {:g} h a "
                      "morphology needs{}",
                      num(D), quick ? "quick" : "full", run, 4.0 * D, quick ? " (the full plan sizes the sheet by D)" : ""));
  }
  for (double r : o.phase_ratio)
    if (!(r > 0.0))
      throw io::SpecError("--phase-ratio", 0, "",
                          fmt::format("r = {}: (σ_y/E)/γ_s must be positive (inf: brittle)", r));
  Plan p;
  p.seeds = o.seeds;
  p.quick = quick;
  const double g = p.fracture_strain;
  p.morphology_D = quick ? 12.0 : 25.0;
  if (quick) {
    p.phase_D = {6.0, 12.0};
    p.phase_ratio = {1.0, 0.25};
    p.blade_widths = {10.0, 15.0};
  } else {
    p.phase_D = {6.0, 12.0, 25.0, 50.0};
    p.phase_ratio = {std::numeric_limits<double>::infinity(), 1.0, 0.5, 0.25, 0.1, 0.025};
    p.blade_widths = {10.0, 15.0, 20.0, 30.0};
  }
  if (!o.phase_D.empty()) p.phase_D = o.phase_D;
  if (!o.phase_ratio.empty()) p.phase_ratio = o.phase_ratio;
  auto find = [&](const std::string& id) -> CaseSpec* {
    for (auto& c : p.cases)
      if (c.id == id) return &c;
    return nullptr;
  };
  for (double r : {std::numeric_limits<double>::infinity(), 0.25, 0.025}) {
    CaseSpec c = cylinder_case(p.morphology_D, r, quick, g);
    c.morphology_case = true;
    c.golden = quick;
    p.cases.push_back(std::move(c));
  }
  for (double D : p.phase_D)
    for (double r : p.phase_ratio) {
      CaseSpec c = cylinder_case(D, r, quick, g);
      if (CaseSpec* e = find(c.id)) {
        e->phase_cell = true;
        continue;
      }
      c.phase_cell = true;
      c.golden = quick && D <= 10.0 && r == 1.0;
      p.cases.push_back(std::move(c));
    }
  for (double w : p.blade_widths) {
    CaseSpec c = blade_case(w, quick, g);
    c.morphology_case = w == 15.0;
    c.golden = quick && w == 15.0;
    p.cases.push_back(std::move(c));
  }
  {
    CaseSpec c = cone_case(1.0 / 20.0, quick, g);
    c.morphology_case = true;
    c.golden = quick;
    p.cases.push_back(std::move(c));
    p.cases.push_back(cone_case(std::numeric_limits<double>::infinity(), quick, g));
  }
  // seed copies of every cylinder case, each after its seed-1 case
  if (p.seeds > 1) {
    std::vector<CaseSpec> all;
    for (const auto& c : p.cases) {
      all.push_back(c);
      if (c.kind != CaseKind::cylinder) continue;
      for (int k = 2; k <= p.seeds; ++k) {
        CaseSpec s = c;
        s.id = fmt::format("{}_seed{}", c.id, k);
        s.seed = k;
        s.sets.push_back(fmt::format("sheet.seed={}", k));
        s.golden = false;
        s.morphology_case = false;  // the Fig. 2a-c rows read seed 1; the grid and transition rows all seeds
        s.title = fmt::format("{}, seed {}", c.title, k);
        all.push_back(std::move(s));
      }
    }
    p.cases = std::move(all);
  }
  return p;
}

}  // namespace tearlab::validation
