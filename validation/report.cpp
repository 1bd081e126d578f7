#include "validation/report.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "validation/comparison.hpp"

namespace tearlab::validation {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;
/// Brittle toughness measured by trouser tearing: Γ / (E h γ_s²) (docs/results.md).
constexpr double kTrouserToughness = 2.26;

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
std::string g3(double v) { return std::isfinite(v) ? fmt::format("{:.3g}", v) : std::string("—"); }

// The lattice's and the FEM's run of one case side by side (tearlab compare's figures), when the
// report has both solvers and both runs of the case finished.
std::optional<Comparison> paired(const ValidationReport& r, const CaseOutcome& c) {
  int il = -1, ifem = -1;
  for (std::size_t i = 0; i < r.solvers.size() && i < c.solvers.size(); ++i) {
    if (r.solvers[i] == "lattice") il = static_cast<int>(i);
    if (r.solvers[i] == "fem") ifem = static_cast<int>(i);
  }
  if (il < 0 || ifem < 0) return std::nullopt;
  const SolverOutcome& a = c.solvers[static_cast<std::size_t>(il)];
  const SolverOutcome& b = c.solvers[static_cast<std::size_t>(ifem)];
  if (!a.run || !b.run) return std::nullopt;
  try {
    return compare_runs(*a.run, *b.run);
  } catch (const std::invalid_argument&) {  // different thickness: not comparable
    return std::nullopt;
  }
}

const char* status_text(SolverOutcome::Status s) {
  switch (s) {
    case SolverOutcome::Status::ok: return "ok";
    case SolverOutcome::Status::not_run: return "not run";
    case SolverOutcome::Status::failed: return "failed";
  }
  return "unknown";
}

std::string missing_text(const SolverOutcome& o) {
  return fmt::format("{}: {}", status_text(o.status), o.reason.empty() ? std::string("no reason given") : o.reason);
}

const RunMetrics* metrics_of(const CaseOutcome& c, std::size_t s) {
  if (s >= c.solvers.size()) return nullptr;
  const SolverOutcome& o = c.solvers[s];
  return o.status == SolverOutcome::Status::ok && o.run ? &o.run->metrics : nullptr;
}

std::string percent(double v, double ref) {
  if (!std::isfinite(v) || !std::isfinite(ref) || ref == 0.0) return "";
  return fmt::format("{:+.0f} %", 100.0 * (v - ref) / std::abs(ref));
}

TableCell not_run_cell(const std::vector<const CaseOutcome*>& cases, std::size_t s) {
  for (const auto* c : cases)
    if (s < c->solvers.size() && c->solvers[s].status != SolverOutcome::Status::ok)
      return {missing_text(c->solvers[s]), status_text(c->solvers[s].status), ""};
  return {"not run: no case", "not run", ""};
}

/// A numeric cell: value v against paper p with |v − p| <= tol.
TableCell numeric_cell(double v, double paper, double tol, const std::string& extra = "") {
  TableCell c;
  c.text = g3(v) + (extra.empty() ? "" : " " + extra);
  if (!std::isfinite(v)) {
    c.verdict = "no";
    c.miss = "not measurable" + (extra.empty() ? std::string() : " " + extra);
    return c;
  }
  const bool ok = std::abs(v - paper) <= tol;
  c.verdict = ok ? "yes" : "no";
  if (!ok) c.miss = fmt::format("{} against {} ({}; tolerance ± {})", g3(v), g3(paper), percent(v, paper), g3(tol));
  return c;
}

double tan_deg(double deg) { return std::tan(deg * kPi / 180.0); }

/// Labels counted, most frequent first: "straight" when all agree ("straight 3" for several),
/// else "oscillatory 2, straight 1".
std::string label_counts_text(const std::vector<std::string>& labels) {
  std::vector<std::pair<std::string, int>> counts;
  for (const auto& l : labels) {
    auto it = std::find_if(counts.begin(), counts.end(), [&](const auto& p) { return p.first == l; });
    if (it == counts.end())
      counts.emplace_back(l, 1);
    else
      ++it->second;
  }
  if (counts.empty()) return "—";
  std::stable_sort(counts.begin(), counts.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  if (counts.size() == 1) return labels.size() == 1 ? counts[0].first : fmt::format("{} {}", counts[0].first, counts[0].second);
  std::string t;
  for (const auto& [l, k] : counts) t += (t.empty() ? "" : ", ") + fmt::format("{} {}", l, k);
  return t;
}

/// The labels of one phase-diagram cell over its seeds (label_counts_text), with the runs that
/// did not finish counted by their status.
std::string phase_cell_text(const std::vector<const CaseOutcome*>& cell, std::size_t s) {
  std::vector<std::string> labels;
  for (const auto* c : cell) {
    const RunMetrics* m = metrics_of(*c, s);
    labels.push_back(m ? to_string(m->morphology.label)
                       : std::string(s < c->solvers.size() ? status_text(c->solvers[s].status) : "not run"));
  }
  return label_counts_text(labels);
}

/// The finite values of v.
std::vector<double> finite_values(const std::vector<double>& v) {
  std::vector<double> x;
  for (double a : v)
    if (std::isfinite(a)) x.push_back(a);
  return x;
}

/// Mean of the finite values of v; NaN for none.
double finite_mean(const std::vector<double>& v) {
  const std::vector<double> x = finite_values(v);
  double m = 0.0;
  for (double a : x) m += a;
  return x.empty() ? kNaN : m / static_cast<double>(x.size());
}

/// "m ± sd" of the finite values (sd: sample standard deviation; "m" alone for one value; "—" for none).
std::string mean_sd_text(const std::vector<double>& v) {
  const std::vector<double> x = finite_values(v);
  if (x.empty()) return "—";
  const double m = finite_mean(x);
  if (x.size() == 1) return g3(m);
  double q = 0.0;
  for (double a : x) q += (a - m) * (a - m);
  const double sd = std::sqrt(q / static_cast<double>(x.size() - 1));
  return fmt::format("{} ± {}{}", g3(m), g3(sd), x.size() < v.size() ? fmt::format(" ({} of {})", x.size(), v.size()) : "");
}

}  // namespace

PowerLawFit power_law_fit(const std::vector<double>& x, const std::vector<double>& y, double fixed_exponent) {
  PowerLawFit f;
  std::vector<double> lx, ly;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i)
    if (x[i] > 0.0 && y[i] > 0.0 && std::isfinite(x[i]) && std::isfinite(y[i])) {
      lx.push_back(std::log(x[i]));
      ly.push_back(std::log(y[i]));
    }
  f.points = lx.size();
  if (lx.empty()) return f;
  const double n = static_cast<double>(lx.size());
  double mx = 0.0, my = 0.0, mr = 0.0;
  for (std::size_t i = 0; i < lx.size(); ++i) {
    mx += lx[i];
    my += ly[i];
    mr += ly[i] - fixed_exponent * lx[i];
  }
  mx /= n;
  my /= n;
  f.prefactor_fixed = std::exp(mr / n);
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < lx.size(); ++i) {
    sxx += (lx[i] - mx) * (lx[i] - mx);
    sxy += (lx[i] - mx) * (ly[i] - my);
    syy += (ly[i] - my) * (ly[i] - my);
  }
  if (lx.size() < 2 || !(sxx > 1e-24)) return f;
  f.exponent = sxy / sxx;
  f.prefactor = std::exp(my - f.exponent * mx);
  f.r2 = syy > 0.0 ? (sxy * sxy) / (sxx * syy) : 1.0;
  return f;
}

PerforationForce perforation_force(const History& hist, const Setup& setup, double half_angle_deg) {
  PerforationForce p;
  const Eigen::Vector3d d = unit_tool_direction(setup);
  const std::size_t n = hist.rows();
  std::vector<double> push(n);
  double peak = 0.0, u_end = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    push[i] = -hist.force[i].dot(d);
    if (std::isfinite(push[i])) peak = std::max(peak, push[i]);
    u_end = std::max(u_end, hist.tool_displacement[i]);
  }
  if (!(peak > 0.0)) return p;
  for (std::size_t i = 0; i < n; ++i)
    if (push[i] > 0.01 * peak) {
      p.contact_displacement = hist.tool_displacement[i];
      break;
    }
  const double from = p.contact_displacement + 0.5 * (u_end - p.contact_displacement);
  double s = 0.0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (hist.tool_displacement[i] >= from && std::isfinite(push[i])) {
      s += push[i];
      ++k;
    }
  if (k == 0) return p;
  p.mean_push = s / static_cast<double>(k);
  const double t = tan_deg(half_angle_deg);
  if (t > 0.0) p.radial_force = p.mean_push / t;
  return p;
}

ValidationReport build_report(const Plan& plan, const std::vector<std::string>& solvers, std::vector<CaseOutcome> cases) {
  ValidationReport r;
  r.plan = plan;
  r.solvers = solvers;
  r.cases = std::move(cases);
  const std::size_t ns = solvers.size();
  const double gs = plan.fracture_strain;
  auto select = [&](const std::function<bool(const CaseSpec&)>& pred) {
    std::vector<const CaseOutcome*> v;
    for (const auto& c : r.cases)
      if (pred(c.spec)) v.push_back(&c);
    return v;
  };

  // ---- morphology rows
  auto label_row = [&](const std::string& quantity, const std::string& paper,
                       const std::function<bool(const CaseSpec&)>& pred) {
    TableRow row{quantity, paper, "exact", {}};
    const auto cs = select(pred);
    for (std::size_t s = 0; s < ns; ++s) {
      const RunMetrics* m = cs.empty() ? nullptr : metrics_of(*cs.front(), s);
      if (!m) {
        row.cells.push_back(not_run_cell(cs, s));
        continue;
      }
      TableCell c;
      c.text = to_string(m->morphology.label);
      c.verdict = c.text == paper ? "yes" : "no";
      if (c.verdict == "no")
        c.miss = fmt::format("labelled {} instead of {} ({}; {} crack(s))", c.text, paper, m->morphology.reason,
                             m->crack_count);
      row.cells.push_back(std::move(c));
    }
    r.table.push_back(std::move(row));
  };
  const double Dm = plan.morphology_D;
  auto morph_cyl = [&](double ratio) {
    return [=](const CaseSpec& c) {
      return c.kind == CaseKind::cylinder && c.morphology_case && c.D == Dm &&
             (std::isinf(ratio) ? std::isinf(c.yield_ratio) : std::abs(c.yield_ratio - ratio) < 1e-12);
    };
  };
  label_row(fmt::format("Fig. 2a: brittle sheet, cylinder D = {:g} h", Dm), "oscillatory",
            morph_cyl(std::numeric_limits<double>::infinity()));
  label_row(fmt::format("Fig. 2b: σ_y/E = γ_s/4, D = {:g} h", Dm), "two_crack_tongue", morph_cyl(0.25));
  label_row(fmt::format("Fig. 2c: σ_y/E = γ_s/40, D = {:g} h", Dm), "concertina", morph_cyl(0.025));

  // ---- transition rows (all cylinder cases)
  auto count_row = [&](const std::string& quantity, const std::string& paper,
                       const std::function<bool(const CaseSpec&)>& pred,
                       const std::function<bool(Morphology)>& agrees) {
    TableRow row{quantity, paper, "every case", {}};
    const auto cs = select(pred);
    for (std::size_t s = 0; s < ns; ++s) {
      std::size_t ran = 0, ok = 0, missing = 0;
      std::vector<std::string> misses;
      for (const auto* c : cs) {
        const RunMetrics* m = metrics_of(*c, s);
        if (!m) {
          ++missing;
          continue;
        }
        ++ran;
        if (agrees(m->morphology.label))
          ++ok;
        else
          misses.push_back(fmt::format("{} → {}", c->spec.id, to_string(m->morphology.label)));
      }
      if (cs.empty()) {
        row.cells.push_back({"no case in this plan", "n/a", ""});
        continue;
      }
      if (ran == 0) {
        row.cells.push_back(not_run_cell(cs, s));
        continue;
      }
      TableCell c;
      c.text = fmt::format("{}/{} cases agree", ok, ran) + (missing ? fmt::format(" ({} not run)", missing) : "");
      c.verdict = ok == ran ? "yes" : "no";
      if (ok != ran) {
        std::string l;
        for (const auto& x : misses) l += (l.empty() ? "" : ", ") + x;
        c.miss = fmt::format("{} of {} cases disagree: {}", ran - ok, ran, l);
      }
      row.cells.push_back(std::move(c));
    }
    r.table.push_back(std::move(row));
  };
  count_row("transition: one crack for σ_y/E ≥ γ_s/2 (D > 10 h)", "oscillatory",
            [](const CaseSpec& c) { return c.kind == CaseKind::cylinder && c.D > 10.0 && c.yield_ratio >= 0.5; },
            [](Morphology m) { return m == Morphology::oscillatory; });
  count_row("transition: two cracks for σ_y/E < γ_s/2 (D > 10 h)", "two_crack_tongue or concertina",
            [](const CaseSpec& c) { return c.kind == CaseKind::cylinder && c.D > 10.0 && c.yield_ratio < 0.5; },
            [](Morphology m) { return m == Morphology::two_crack_tongue || m == Morphology::concertina; });
  count_row("straight cracks for D ≲ 10 h", "straight",
            [](const CaseSpec& c) { return c.kind == CaseKind::cylinder && c.D <= 10.0; },
            [](Morphology m) { return m == Morphology::straight; });

  // ---- concertina (blade cases)
  label_row("Fig. 3: blade 15 h over a substrate", "concertina",
            [](const CaseSpec& c) { return c.kind == CaseKind::blade && c.morphology_case; });
  const auto blades = select([](const CaseSpec& c) { return c.kind == CaseKind::blade; });
  TableRow lw_exp{"Fig. 3d: exponent of λ(w)", "2/3", "± 0.15", {}};
  TableRow lw_c{"Fig. 3d: c_λ in λ = c_λ w^{2/3} h^{1/3}", "2.1 ± 0.1", "± 0.3", {}};
  TableRow wx_exp{"Fig. 3e: exponent of w(x)", "3/4", "± 0.15", {}};
  TableRow wx_c{"Fig. 3e: c_θ in w = c_θ h^{1/4} x^{3/4}", "2.4", "± 0.4", {}};
  json derived_solvers = json::object();
  for (std::size_t s = 0; s < ns; ++s) {
    std::vector<double> w, lam, px, pw;
    json pts = json::array();
    std::size_t ran = 0;
    double h = 1.0;
    for (const auto* c : blades) {
      const RunMetrics* m = metrics_of(*c, s);
      if (!m) continue;
      ++ran;
      h = m->setup.thickness;
      const auto& cc = m->concertina;
      pts.push_back({{"case", c->spec.id},
                     {"blade_width", c->spec.D},
                     {"mean_tongue_width", num(cc.mean_tongue_width)},
                     {"fold_wavelength", num(cc.fold_wavelength)},
                     {"morphology", to_string(m->morphology.label)}});
      if (std::isfinite(cc.mean_tongue_width) && std::isfinite(cc.fold_wavelength)) {
        w.push_back(cc.mean_tongue_width);
        lam.push_back(cc.fold_wavelength);
      }
      if (m->tongue.valid)
        for (std::size_t i = 0; i < m->tongue.x.size(); ++i)
          if (m->tongue.x[i] > 0.0 && m->tongue.w[i] >= m->options.tongue_min_width) {
            px.push_back(m->tongue.x[i]);
            pw.push_back(m->tongue.w[i]);
          }
    }
    const PowerLawFit flw = power_law_fit(w, lam, 2.0 / 3.0);
    const PowerLawFit fwx = power_law_fit(px, pw, 0.75);
    const double c_lambda = flw.prefactor_fixed / std::cbrt(h);
    const double c_theta = fwx.prefactor_fixed / std::pow(h, 0.25);
    json jc = {{"points", pts},
               {"lambda_w", {{"points", flw.points}, {"exponent", num(flw.exponent)}, {"prefactor", num(flw.prefactor)},
                             {"r2", num(flw.r2)}, {"c_lambda", num(c_lambda)}}},
               {"w_x", {{"points", fwx.points}, {"exponent", num(fwx.exponent)}, {"prefactor", num(fwx.prefactor)},
                        {"r2", num(fwx.r2)}, {"c_theta", num(c_theta)}, {"x", px}, {"w", pw}}}};
    derived_solvers[solvers[s]]["concertina"] = jc;
    if (ran == 0) {
      for (TableRow* row : {&lw_exp, &lw_c, &wx_exp, &wx_c}) row->cells.push_back(not_run_cell(blades, s));
      continue;
    }
    const std::string pts_lw = fmt::format("({} case(s) with a fold period and a tongue)", flw.points);
    lw_exp.cells.push_back(numeric_cell(flw.exponent, 2.0 / 3.0, 0.15, pts_lw));
    lw_c.cells.push_back(numeric_cell(c_lambda, 2.1, 0.3, pts_lw));
    const std::string pts_wx = fmt::format("({} tongue points)", fwx.points);
    wx_exp.cells.push_back(numeric_cell(fwx.exponent, 0.75, 0.15, pts_wx));
    wx_c.cells.push_back(numeric_cell(c_theta, 2.4, 0.4, pts_wx));
  }
  for (TableRow* row : {&lw_exp, &lw_c, &wx_exp, &wx_c}) r.table.push_back(std::move(*row));

  // ---- perforation
  label_row("Fig. 4: ductile cone, σ_y/E = γ_s/20", "petals",
            [](const CaseSpec& c) { return c.kind == CaseKind::cone && !std::isinf(c.yield_ratio); });
  {
    TableRow petals{"Fig. 4: number of petals", "4", "exact", {}};
    const auto cones = select([](const CaseSpec& c) { return c.kind == CaseKind::cone && !std::isinf(c.yield_ratio); });
    for (std::size_t s = 0; s < ns; ++s) {
      const RunMetrics* m = cones.empty() ? nullptr : metrics_of(*cones.front(), s);
      if (!m) {
        petals.cells.push_back(not_run_cell(cones, s));
        continue;
      }
      TableCell c{fmt::format("{}", m->petals.count), m->petals.count == 4 ? "yes" : "no", ""};
      if (m->petals.count != 4) c.miss = fmt::format("{} petals instead of 4", m->petals.count);
      petals.cells.push_back(std::move(c));
    }
    r.table.push_back(std::move(petals));
  }
  {
    TableRow force{"perforation force F/(Γ h), brittle cone", "5.66 (n = 4)", "± 15 %", {}};
    // the paper's law with the run's own number of cracks (its 5.66 is the law at its n = 4)
    TableRow law{"perforation law F/(Γ h) = n/cos(π/n) at the run's n, brittle cone", "n/cos(π/n)", "± 15 %", {}};
    const auto cones = select([](const CaseSpec& c) { return c.kind == CaseKind::cone && std::isinf(c.yield_ratio); });
    for (std::size_t s = 0; s < ns; ++s) {
      const RunMetrics* m = cones.empty() ? nullptr : metrics_of(*cones.front(), s);
      if (!m) {
        force.cells.push_back(not_run_cell(cones, s));
        law.cells.push_back(not_run_cell(cones, s));
        continue;
      }
      const SolverOutcome& o = cones.front()->solvers[s];
      const io::Scenario& sc = o.run->scenario;
      const History hist = read_history(o.run->dir / "history.csv");
      const PerforationForce pf = perforation_force(hist, m->setup, sc.tool.half_angle_deg);
      const double h = m->setup.thickness, E = sc.material.E;
      const double gamma_ref = kTrouserToughness * E * h * gs * gs;
      const double ratio_ref = pf.radial_force / (gamma_ref * h);
      const double ratio_run = pf.radial_force / (m->toughness.Gamma * h);
      const int n = m->petals.count;
      const double n_rule = n >= 3 ? n / std::cos(kPi / n) : kNaN;
      derived_solvers[solvers[s]]["perforation"] = {
          {"case", cones.front()->spec.id},     {"contact_displacement", num(pf.contact_displacement)},
          {"mean_push", num(pf.mean_push)},     {"radial_force", num(pf.radial_force)},
          {"Gamma_trouser", num(gamma_ref)},    {"Gamma_run", num(m->toughness.Gamma)},
          {"F_over_Gamma_h", num(ratio_ref)},   {"F_over_Gamma_run_h", num(ratio_run)},
          {"cracks", n},                        {"n_over_cos_pi_n", num(n_rule)}};
      force.cells.push_back(numeric_cell(
          ratio_ref, 5.66, 0.15 * 5.66,
          fmt::format("(Γ = 2.26 E h γ_s²; with the run's Γ = {} E h: {}; {} cracks, n/cos(π/n) = {})",
                      g3(m->toughness.Gamma), g3(ratio_run), n, g3(n_rule))));
      if (n >= 3) {
        law.cells.push_back(numeric_cell(ratio_ref, n_rule, 0.15 * n_rule,
                                         fmt::format("({} cracks: n/cos(π/n) = {})", n, g3(n_rule))));
      } else {
        TableCell c{fmt::format("{} ({} crack(s))", g3(ratio_ref), n), "no", ""};
        c.miss = fmt::format("{} crack(s): the law (a polygonal hole of n >= 3 corners) has no finite value", n);
        law.cells.push_back(std::move(c));
      }
    }
    r.table.push_back(std::move(force));
    r.table.push_back(std::move(law));
  }

  // ---- brittle cylinder numbers
  {
    const auto br = select(morph_cyl(std::numeric_limits<double>::infinity()));
    TableRow tough{"brittle toughness Γ/(E h), γ_s = 0.4", "~0.1", "factor 2", {}};
    TableRow lam{"brittle oscillation λ/D", "∝ D (no value)", "—", {}};
    TableRow amp{"brittle oscillation A/D", "∝ D (no value)", "—", {}};
    for (std::size_t s = 0; s < ns; ++s) {
      const RunMetrics* m = br.empty() ? nullptr : metrics_of(*br.front(), s);
      if (!m) {
        for (TableRow* row : {&tough, &lam, &amp}) row->cells.push_back(not_run_cell(br, s));
        continue;
      }
      const double G = m->toughness.Gamma;
      TableCell c{g3(G), "", ""};
      const bool ok = std::isfinite(G) && G >= 0.05 && G <= 0.2;
      c.verdict = ok ? "yes" : "no";
      if (!ok) c.miss = fmt::format("Γ/(E h) = {} (outside [0.05, 0.2])", g3(G));
      tough.cells.push_back(std::move(c));
      lam.cells.push_back({g3(m->oscillation.wavelength_over_D), "n/a", ""});
      amp.cells.push_back({g3(m->oscillation.amplitude_over_D), "n/a", ""});
    }
    for (TableRow* row : {&tough, &lam, &amp}) r.table.push_back(std::move(*row));
  }

  // ---- phase diagram data
  for (std::size_t s = 0; s < ns; ++s) {
    json cells = json::array();
    for (const auto& c : r.cases) {
      if (c.spec.kind != CaseKind::cylinder) continue;
      const RunMetrics* m = metrics_of(c, s);
      cells.push_back({{"case", c.spec.id},
                       {"seed", c.spec.seed},
                       {"D", c.spec.D},
                       {"yield_ratio", std::isinf(c.spec.yield_ratio) ? json("inf") : json(c.spec.yield_ratio)},
                       {"paper", c.spec.paper_morphology},
                       {"label", m ? json(to_string(m->morphology.label)) : json(nullptr)},
                       {"status", status_text(c.solvers[s].status)}});
    }
    derived_solvers[solvers[s]]["phase_diagram"] = cells;
  }
  r.derived = {{"solvers", derived_solvers}};

  // ---- seed ensembles: each seed-1 case with its copies <id>_seed<k>
  for (const auto& base : r.cases) {
    if (base.spec.seed != 1) continue;
    std::vector<const CaseOutcome*> members;
    for (const auto& c : r.cases)
      if (case_matches(c.spec, base.spec.id)) members.push_back(&c);
    if (members.size() < 2) continue;
    std::stable_sort(members.begin(), members.end(),
                     [](const CaseOutcome* a, const CaseOutcome* b) { return a->spec.seed < b->spec.seed; });
    SeedEnsemble e;
    e.case_id = base.spec.id;
    // each finished run's crack trace, formed once, and its thickness
    struct Trace {
      std::vector<Polyline> lines;
      double h;
    };
    std::vector<std::vector<Trace>> runs(ns);
    // mean path distance in h (comparison.hpp); NaN for runs of different thickness (not comparable)
    auto distance = [](const Trace& a, const Trace& b) {
      if (!(std::abs(a.h - b.h) <= 1e-9 * std::max(std::abs(a.h), std::abs(b.h))) || !(a.h > 0.0)) return kNaN;
      return path_distance(a.lines, b.lines, 0.1 * a.h).mean / a.h;
    };
    for (std::size_t s = 0; s < ns; ++s) {
      SolverEnsemble se;
      se.solver = solvers[s];
      for (const CaseOutcome* c : members)
        if (const RunMetrics* m = metrics_of(*c, s)) {
          runs[s].push_back({crack_trace(*m), m->setup.thickness});
          se.seeds.push_back(c->spec.seed);
          se.cases.push_back(c->spec.id);
          se.labels.push_back(to_string(m->morphology.label));
          se.mean_force.push_back(m->force.mean_push);
          se.peak_force.push_back(m->force.peak_push);
          se.dissipated.push_back(m->toughness.dissipated);
        }
      for (std::size_t i = 0; i < runs[s].size(); ++i)
        for (std::size_t j = i + 1; j < runs[s].size(); ++j) se.path_pairs.push_back(distance(runs[s][i], runs[s][j]));
      e.solvers.push_back(std::move(se));
    }
    const auto il = std::find(solvers.begin(), solvers.end(), "lattice") - solvers.begin();
    const auto ifem = std::find(solvers.begin(), solvers.end(), "fem") - solvers.begin();
    if (static_cast<std::size_t>(il) < ns && static_cast<std::size_t>(ifem) < ns)
      for (const Trace& a : runs[static_cast<std::size_t>(il)])
        for (const Trace& b : runs[static_cast<std::size_t>(ifem)]) e.cross_pairs.push_back(distance(a, b));
    r.ensembles.push_back(std::move(e));
  }
  return r;
}

json report_json(const ValidationReport& r) {
  json j;
  j["quick"] = r.plan.quick;
  j["fracture_strain"] = r.plan.fracture_strain;
  j["solvers"] = r.solvers;
  j["phase_D"] = r.plan.phase_D;
  json pr = json::array();
  for (double x : r.plan.phase_ratio) pr.push_back(std::isinf(x) ? json("inf") : json(x));
  j["phase_ratio"] = pr;
  j["seeds"] = r.plan.seeds;
  if (!r.ensembles.empty()) {
    auto nums = [](const std::vector<double>& v) {
      json a = json::array();
      for (double x : v) a.push_back(num(x));
      return a;
    };
    json ens = json::array();
    for (const auto& e : r.ensembles) {
      json js = json::object();
      for (const auto& se : e.solvers)
        js[se.solver] = {{"seeds", se.seeds},          {"cases", se.cases},       {"labels", se.labels},
                         {"mean_force", nums(se.mean_force)}, {"peak_force", nums(se.peak_force)},
                         {"dissipated", nums(se.dissipated)}, {"path_pairs", nums(se.path_pairs)}};
      ens.push_back({{"case", e.case_id}, {"solvers", js}, {"cross_pairs", nums(e.cross_pairs)}});
    }
    j["ensembles"] = ens;
  }
  json cases = json::array();
  for (const auto& c : r.cases) {
    json jc = {{"id", c.spec.id},
               {"kind", c.spec.kind == CaseKind::cylinder ? "cylinder" : (c.spec.kind == CaseKind::blade ? "blade" : "cone")},
               {"title", c.spec.title},
               {"scenario", c.spec.scenario},
               {"sets", c.spec.sets},
               {"D", c.spec.D},
               {"yield_ratio", std::isinf(c.spec.yield_ratio) ? json("inf") : json(c.spec.yield_ratio)},
               {"morphology_case", c.spec.morphology_case},
               {"phase_cell", c.spec.phase_cell},
               {"golden", c.spec.golden},
               {"seed", c.spec.seed},
               {"paper_morphology", c.spec.paper_morphology}};
    if (const std::optional<Comparison> pc = paired(r, c))
      jc["paired"] = {{"path_mean", num(pc->path.mean)},
                      {"path_hausdorff", num(pc->path.hausdorff)},
                      {"mean_force_ratio", num(pc->mean_force_ratio)},
                      {"peak_force_ratio", num(pc->peak_force_ratio)},
                      {"dissipated_ratio", num(pc->dissipated_ratio)},
                      {"same_morphology", pc->a.morphology == pc->b.morphology}};
    json runs = json::object();
    for (const auto& o : c.solvers) {
      json jo = {{"status", status_text(o.status)}, {"reason", o.reason}, {"reused", o.reused}, {"wall_s", num(o.wall_s)}};
      if (o.run) {
        const RunMetrics& m = o.run->metrics;
        jo["dir"] = o.run->dir.string();
        jo["morphology"] = to_string(m.morphology.label);
        jo["morphology_reason"] = m.morphology.reason;
        jo["crack_count"] = m.crack_count;
        jo["crack_length"] = num(m.total_crack_length);
        jo["wavelength"] = num(m.oscillation.wavelength);
        jo["amplitude"] = num(m.oscillation.amplitude);
        jo["tongue_mean_width"] = num(m.tongue.mean_width);
        jo["fold_wavelength"] = num(m.concertina.fold_wavelength);
        jo["petals"] = m.petals.count;
        jo["petal_angles_deg"] = m.petals.angles_deg;
        jo["peak_force"] = num(m.force.peak_push);
        jo["mean_force"] = num(m.force.mean_push);
        jo["Gamma"] = num(m.toughness.Gamma);
        json trace = json::array();
        for (const auto& c2 : m.fronts.cracks) {
          json l = json::array();
          for (const auto& p : c2.path) l.push_back({p.x, p.y});
          trace.push_back(std::move(l));
        }
        jo["fronts"] = std::move(trace);
      }
      if (o.has_reference) {
        jo["reference"] = {{"file", o.reference_file.string()}, {"ok", o.reference.ok},
                           {"failures", o.reference.failures()}};
      }
      runs[o.solver] = std::move(jo);
    }
    jc["runs"] = std::move(runs);
    cases.push_back(std::move(jc));
  }
  j["cases"] = std::move(cases);
  json table = json::array();
  for (const auto& row : r.table) {
    json cells = json::object();
    for (std::size_t s = 0; s < row.cells.size() && s < r.solvers.size(); ++s)
      cells[r.solvers[s]] = {{"text", row.cells[s].text}, {"verdict", row.cells[s].verdict}, {"miss", row.cells[s].miss}};
    table.push_back({{"quantity", row.quantity}, {"paper", row.paper}, {"tolerance", row.tolerance}, {"cells", cells}});
  }
  j["table"] = std::move(table);
  j["derived"] = r.derived;
  return j;
}

namespace {

std::string solver_title(const std::string& s) {
  if (s == "fem") return "FEM";
  return s;
}

std::string md_escape(std::string s) {
  std::string o;
  for (char c : s) {
    if (c == '|') o += "\\|";
    else if (c == '\n') o += ' ';
    else o += c;
  }
  return o;
}

}  // namespace

std::string render_role(const std::string& case_id, const std::string& solver) {
  return "render/" + case_id + "/" + solver;
}

std::string report_markdown(const ValidationReport& r, const std::vector<std::pair<std::string, std::string>>& figures,
                            const std::vector<std::string>& header) {
  auto figure = [&](const std::string& role, const std::string& caption) -> std::string {
    for (const auto& [k, f] : figures)
      if (k == role) return fmt::format("![{}]({})\n\n", caption, f);
    return fmt::format("(figure `{}` not drawn: see the log of the plotting step)\n\n", role);
  };
  std::string s;
  s += fmt::format("# tearlab validation report ({})\n\n", r.plan.quick ? "quick" : "full");
  for (const auto& l : header) s += l + "  \n";
  s += "\nReference: T. Tallinen & L. Mahadevan, PRL 107, 245502 (2011). Rules, distances and tolerances: "
       "docs/validation.md. Lengths in h, forces in E h², energies in E h³.\n\n";
  if (r.plan.quick)
    s += "**Quick plan**: reduced sheets and tool sizes (D = 6–12 h instead of the paper's 100 h), so that every "
         "case runs in well under two minutes on one thread. Disagreements at these sizes are not a verdict on the "
         "paper-scale behaviour; the full plan (`tearlab validate`) runs larger cases.\n\n";

  // summary table
  s += "## Summary\n\n| quantity | paper |";
  for (const auto& sv : r.solvers) s += " " + solver_title(sv) + " |";
  s += " tolerance | within tolerance? |\n|---|---|";
  for (std::size_t i = 0; i < r.solvers.size(); ++i) s += "---|";
  s += "---|---|\n";
  for (const auto& row : r.table) {
    s += fmt::format("| {} | {} |", md_escape(row.quantity), md_escape(row.paper));
    std::string verdicts;
    for (std::size_t i = 0; i < r.solvers.size(); ++i) {
      const TableCell& c = row.cells[i];
      s += " " + md_escape(c.text) + " |";
      verdicts += (i ? "; " : "") + solver_title(r.solvers[i]) + ": " + c.verdict;
    }
    s += fmt::format(" {} | {} |\n", md_escape(row.tolerance), verdicts);
  }
  s += "\n## Where a solver misses\n\n";
  for (std::size_t i = 0; i < r.solvers.size(); ++i) {
    std::vector<std::string> misses;
    std::string not_run;
    for (const auto& row : r.table) {
      const TableCell& c = row.cells[i];
      if (c.verdict == "no") misses.push_back(fmt::format("{}: {}", row.quantity, c.miss));
      if ((c.verdict == "not run" || c.verdict == "failed") && not_run.empty()) not_run = c.text;
    }
    std::size_t total = 0, yes = 0;
    for (const auto& row : r.table)
      if (row.cells[i].verdict == "yes" || row.cells[i].verdict == "no") {
        ++total;
        if (row.cells[i].verdict == "yes") ++yes;
      }
    if (total == 0)
      s += fmt::format("**{}**: no quantity measured.", solver_title(r.solvers[i]));
    else
      s += fmt::format("**{}**: {} of {} checked quantities within tolerance.", solver_title(r.solvers[i]), yes, total);
    if (!not_run.empty()) s += fmt::format(" Some quantities were not measured ({}).", md_escape(not_run));
    s += "\n\n";
    for (const auto& m : misses) s += "- " + md_escape(m) + "\n";
    if (!misses.empty()) s += "\n";
  }

  // morphology cases
  s += "## Morphologies (Fig. 2a–c, 3, 4)\n\n";
  s += figure("morphologies", "crack paths of the morphology cases");
  s += figure("forces", "pushing force against tool displacement");
  {
    // the last frame of each case, drawn by `tearlab render` (stretching energy density, log)
    std::string rows;
    for (const auto& c : r.cases) {
      std::string row = fmt::format("| {} |", c.spec.id);
      bool any = false;
      for (const auto& sv : r.solvers) {
        std::string cell = " — |";
        for (const auto& [k, f] : figures)
          if (k == render_role(c.spec.id, sv)) {
            cell = fmt::format(" ![{} {}]({}) |", c.spec.id, sv, f);
            any = true;
          }
        row += cell;
      }
      if (any) rows += row + "\n";
    }
    if (!rows.empty()) {
      s += "Last frame of each run (`tearlab render`: the deformed sheet coloured by its stretching energy density, "
           "log scale; dark marks: broken bonds, deleted elements; grey: the tool):\n\n| case |";
      for (const auto& sv : r.solvers) s += " " + solver_title(sv) + " |";
      s += "\n|---|";
      for (std::size_t i = 0; i < r.solvers.size(); ++i) s += "---|";
      s += "\n" + rows + "\n";
    }
  }
  s += "| case | paper |";
  for (const auto& sv : r.solvers) s += " " + solver_title(sv) + " |";
  s += "\n|---|---|";
  for (std::size_t i = 0; i < r.solvers.size(); ++i) s += "---|";
  s += "\n";
  for (const auto& c : r.cases) {
    if (!c.spec.morphology_case) continue;
    s += fmt::format("| {} ({}) | {} |", c.spec.id, md_escape(c.spec.title), c.spec.paper_morphology);
    for (std::size_t i = 0; i < r.solvers.size(); ++i) {
      const RunMetrics* m = metrics_of(c, i);
      if (!m) {
        s += " " + md_escape(missing_text(c.solvers[i])) + " |";
        continue;
      }
      std::string t = fmt::format("**{}**, {} crack(s), length {} h", to_string(m->morphology.label), m->crack_count,
                                  g3(m->total_crack_length));
      if (m->perforation)
        t += fmt::format(", {} petals", m->petals.count);
      else if (m->oscillation.valid)
        t += fmt::format(", λ/D = {}, A/D = {}", g3(m->oscillation.wavelength_over_D),
                         g3(m->oscillation.amplitude_over_D));
      if (m->tongue.valid) t += fmt::format(", tongue w̄ = {} h", g3(m->tongue.mean_width));
      t += fmt::format(", peak force {}, Γ = {} E h", g3(m->force.peak_push), g3(m->toughness.Gamma));
      s += " " + md_escape(t) + " |";
    }
    s += "\n";
  }
  s += "\n";

  // phase diagram
  s += "## Transition and phase diagram (Fig. 2d)\n\n";
  s += figure("phase_diagram", "phase diagram: morphology label of each cylinder case");
  std::vector<double> Ds, rs;
  for (const auto& c : r.cases)
    if (c.spec.kind == CaseKind::cylinder) {
      if (std::find(Ds.begin(), Ds.end(), c.spec.D) == Ds.end()) Ds.push_back(c.spec.D);
      if (std::find(rs.begin(), rs.end(), c.spec.yield_ratio) == rs.end()) rs.push_back(c.spec.yield_ratio);
    }
  std::sort(Ds.begin(), Ds.end());
  std::sort(rs.begin(), rs.end(), std::greater<double>());
  auto cell_cases = [&](double D, double x) {
    std::vector<const CaseOutcome*> v;
    for (const auto& c : r.cases)
      if (c.spec.kind == CaseKind::cylinder && c.spec.D == D && c.spec.yield_ratio == x) v.push_back(&c);
    return v;
  };
  for (std::size_t i = 0; i < r.solvers.size(); ++i) {
    s += fmt::format("{} (label{} / paper's expectation):\n\n| D [h] \\ σ_y/(E γ_s) |", solver_title(r.solvers[i]),
                     r.plan.seeds > 1 ? " × seeds" : "");
    for (double x : rs) s += " " + ratio_text(x) + " |";
    s += "\n|---|";
    for (std::size_t k = 0; k < rs.size(); ++k) s += "---|";
    s += "\n";
    for (double D : Ds) {
      s += fmt::format("| {:g} |", D);
      for (double x : rs) {
        const auto cc = cell_cases(D, x);
        if (cc.empty()) {
          s += " |";
          continue;
        }
        s += " " + phase_cell_text(cc, i) + " / " + cc.front()->spec.paper_morphology + " |";
      }
      s += "\n";
    }
    s += "\n";
  }
  if (r.plan.seeds > 1) {
    s += fmt::format(
        "Each cell over its {} seeds: mean ± sample standard deviation of the runs that finished (A, λ: the main "
        "crack's oscillation where it has two side changes; max |n|: the main path's largest distance from the tool's "
        "line; tip lead: the median distance of the crack's tip ahead of the tool's leading edge; Γ: fracture energy "
        "per crack area):\n\n",
        r.plan.seeds);
    s += "| solver | D [h] | σ_y/(E γ_s) | labels | cracks | A/D | λ/D | max \\|n\\|/D | tip lead / D | Γ/(E h) |\n"
         "|---|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < r.solvers.size(); ++i)
      for (double D : Ds)
        for (double x : rs) {
          const auto cc = cell_cases(D, x);
          if (cc.empty()) continue;
          std::vector<double> n, a, l, w, lead, g;
          for (const auto* c : cc)
            if (const RunMetrics* m = metrics_of(*c, i)) {
              n.push_back(static_cast<double>(m->crack_count));
              a.push_back(m->oscillation.amplitude_over_D);
              l.push_back(m->oscillation.wavelength_over_D);
              w.push_back(D > 0.0 ? m->oscillation.max_offset / D : kNaN);
              lead.push_back(m->tip_lead.median_over_D);
              g.push_back(m->toughness.Gamma);
            }
          s += fmt::format("| {} | {:g} | {} | {} | {} | {} | {} | {} | {} | {} |\n", solver_title(r.solvers[i]), D,
                           ratio_text(x), phase_cell_text(cc, i), mean_sd_text(n), mean_sd_text(a), mean_sd_text(l),
                           mean_sd_text(w), mean_sd_text(lead), mean_sd_text(g));
        }
    s += "\n";
  }

  // concertina
  s += "## Concertina tearing (Fig. 3d, 3e)\n\n";
  s += figure("concertina_lambda_w", "fold wavelength against tongue width, log-log");
  s += figure("concertina_w_x", "tongue width against tongue length, log-log");
  s += "| case | solver | morphology | mean tongue width w̄ [h] | fold wavelength λ [h] | λ/(w̄^{2/3} h^{1/3}) | "
       "w(x) exponent (single run) |\n|---|---|---|---|---|---|---|\n";
  for (const auto& c : r.cases) {
    if (c.spec.kind != CaseKind::blade) continue;
    for (std::size_t i = 0; i < r.solvers.size(); ++i) {
      const RunMetrics* m = metrics_of(c, i);
      if (!m) {
        s += fmt::format("| {} | {} | {} | | | | |\n", c.spec.id, solver_title(r.solvers[i]),
                         md_escape(missing_text(c.solvers[i])));
        continue;
      }
      s += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", c.spec.id, solver_title(r.solvers[i]),
                       to_string(m->morphology.label), g3(m->concertina.mean_tongue_width),
                       g3(m->concertina.fold_wavelength), g3(m->concertina.c_lambda), g3(m->tongue.exponent));
    }
  }
  s += "\n";

  // perforation
  s += "## Perforation (Fig. 4)\n\n";
  s += figure("perforation", "broken bonds around the cone axis");
  for (std::size_t i = 0; i < r.solvers.size(); ++i) {
    const auto& d = r.derived["solvers"][r.solvers[i]];
    if (!d.contains("perforation")) continue;
    const auto& p = d["perforation"];
    auto v = [&](const char* k) { return p[k].is_number() ? g3(p[k].get<double>()) : std::string("—"); };
    s += fmt::format("{}: brittle cone, contact at u = {} h, mean pushing force over the second half of the travel "
                     "P = {} E h², F = P / tan α = {} E h²; Γ = 2.26 E h γ_s² = {} E h gives F/(Γ h) = {} (paper 5.66); "
                     "the run's own Γ = {} E h gives {}; {} crack(s), n/cos(π/n) = {}.\n\n",
                     solver_title(r.solvers[i]), v("contact_displacement"), v("mean_push"), v("radial_force"),
                     v("Gamma_trouser"), v("F_over_Gamma_h"), v("Gamma_run"), v("F_over_Gamma_run_h"),
                     p["cracks"].get<int>(), v("n_over_cos_pi_n"));
  }

  // the two solvers case by case
  {
    std::string rows;
    for (const auto& c : r.cases) {
      const std::optional<Comparison> pc = paired(r, c);
      if (!pc) continue;
      rows += fmt::format("| {} | {} / {} | {} / {} | {} | {} | {} | {} / {} |\n", c.spec.id, to_string(pc->a.morphology),
                          to_string(pc->b.morphology), g3(pc->path.mean), g3(pc->path.hausdorff),
                          g3(pc->mean_force_ratio), g3(pc->peak_force_ratio), g3(pc->dissipated_ratio),
                          g3(pc->a.wall_time_s), g3(pc->b.wall_time_s));
    }
    if (!rows.empty())
      s += "## Lattice against FEM, case by case\n\n"
           "Both runs of each case read as `tearlab compare` reads them (docs/validation.md): the crack paths' "
           "distance in h, and FEM / lattice ratios of the mean and peak pushing force and of the dissipated "
           "energy (fracture + plastic).\n\n"
           "| case | morphology, lattice / FEM | path distance, mean / Hausdorff [h] | mean force | peak force | "
           "dissipated energy | wall time [s], lattice / FEM |\n|---|---|---|---|---|---|---|\n" +
           rows + "\n";
  }

  // seed to seed
  if (!r.ensembles.empty()) {
    const bool cross = std::any_of(r.ensembles.begin(), r.ensembles.end(), [](const SeedEnsemble& e) { return !e.cross_pairs.empty(); });
    s += "## Seed to seed\n\n"
         "Each case on its sheet seeds, each solver against itself: how far apart two runs of one solver are when "
         "only the seed differs (the lattice's seed draws its sites, the FEM's its out-of-plane imperfection) is the "
         "floor below which a distance between the two solvers says nothing. Path distance: the mean path distance "
         "[h] over every pair of seeds (mean ± standard deviation over the pairs); lattice against FEM over every "
         "lattice seed and every FEM seed. Forces [E h²] and dissipated energy [E h³]: mean ± standard deviation "
         "over the seeds; the ratio is FEM / lattice of the means.\n\n";
    s += figure("seed_ensembles", "each solver's crack fronts over the seeds of a case");
    std::string head = "| case |", rule = "|---|";
    for (const auto& sv : r.solvers) {
      head += fmt::format(" labels, {} | path, {} to {} |", solver_title(sv), solver_title(sv), solver_title(sv));
      rule += "---|---|";
    }
    if (cross) {
      head += " path, lattice to FEM |";
      rule += "---|";
    }
    s += head + "\n" + rule + "\n";
    for (const auto& e : r.ensembles) {
      s += "| " + e.case_id + " |";
      for (const auto& se : e.solvers)
        s += fmt::format(" {} | {} |", md_escape(label_counts_text(se.labels)), mean_sd_text(se.path_pairs));
      if (cross) s += fmt::format(" {} |", mean_sd_text(e.cross_pairs));
      s += "\n";
    }
    s += "\n";
    std::string h2 = "| case |", r2 = "|---|";
    const char* qn[] = {"mean force", "peak force", "dissipated energy"};
    for (const char* q : qn) {
      for (const auto& sv : r.solvers) {
        h2 += fmt::format(" {}, {} |", q, solver_title(sv));
        r2 += "---|";
      }
      if (cross) {
        h2 += " ratio |";
        r2 += "---|";
      }
    }
    s += h2 + "\n" + r2 + "\n";
    for (const auto& e : r.ensembles) {
      s += "| " + e.case_id + " |";
      for (int q = 0; q < 3; ++q) {
        auto values = [q](const SolverEnsemble& se) -> const std::vector<double>& {
          return q == 0 ? se.mean_force : q == 1 ? se.peak_force : se.dissipated;
        };
        const SolverEnsemble *lat = nullptr, *fem = nullptr;
        for (const auto& se : e.solvers) {
          s += fmt::format(" {} |", mean_sd_text(values(se)));
          if (se.solver == "lattice") lat = &se;
          if (se.solver == "fem") fem = &se;
        }
        if (cross) {
          const double a = lat ? finite_mean(values(*lat)) : kNaN, b = fem ? finite_mean(values(*fem)) : kNaN;
          s += fmt::format(" {} |", std::isfinite(a) && std::isfinite(b) && a != 0.0 ? g3(b / a) : std::string("—"));
        }
      }
      s += "\n";
    }
    s += "\n";
  }

  // golden references
  s += "## Golden references (validation/reference/)\n\n| case | solver | reference | result |\n|---|---|---|---|\n";
  for (const auto& c : r.cases)
    for (const auto& o : c.solvers) {
      if (!c.spec.golden) continue;
      std::string res;
      if (!o.has_reference)
        res = "no reference file";
      else if (o.status != SolverOutcome::Status::ok)
        res = missing_text(o);
      else if (o.reference.ok)
        res = fmt::format("pass ({} checks)", o.reference.lines.size());
      else {
        res = fmt::format("**FAIL** ({} of {}):", o.reference.failures(), o.reference.lines.size());
        for (const auto& l : o.reference.lines)
          if (!l.ok) res += fmt::format(" {} = {} (expected {} {});", l.key, l.measured, l.expected, l.tolerance);
      }
      s += fmt::format("| {} | {} | {} | {} |\n", c.spec.id, solver_title(o.solver),
                       o.has_reference ? o.reference_file.filename().string() : "—", md_escape(res));
    }
  s += "\n";

  // runs
  s += "## Runs\n\n| case | solver | status | wall time [s] | directory or reason |\n|---|---|---|---|---|\n";
  for (const auto& c : r.cases)
    for (const auto& o : c.solvers)
      s += fmt::format("| {} | {} | {}{} | {} | {} |\n", c.spec.id, solver_title(o.solver), status_text(o.status),
                       o.reused ? " (reused)" : "", std::isfinite(o.wall_s) ? fmt::format("{:.1f}", o.wall_s) : "—",
                       md_escape(o.run ? o.run->dir.string() : o.reason));
  return s;
}

std::string table_csv(const ValidationReport& r) {
  auto q = [](const std::string& v) {
    std::string o = "\"";
    for (char c : v) o += c == '"' ? std::string("\"\"") : std::string(1, c);
    return o + "\"";
  };
  std::string s = "# " + std::string("units: non-dimensional (h = 1, E = 1, rho = 1)") + "\n";
  s += "# tearlab validate summary table: one row per quantity; values as text\n";
  s += "quantity,paper,tolerance";
  for (const auto& sv : r.solvers) s += "," + sv + "," + sv + "_within_tolerance";
  s += "\n";
  for (const auto& row : r.table) {
    s += q(row.quantity) + "," + q(row.paper) + "," + q(row.tolerance);
    for (const auto& c : row.cells) s += "," + q(c.text) + "," + q(c.verdict);
    s += "\n";
  }
  return s;
}

}  // namespace tearlab::validation
