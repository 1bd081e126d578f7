#pragma once
// `tearlab analyse OUTDIR`: the validation metrics of a finished run (crack fronts, oscillation
// wavelength and amplitude, tongue width, petals, force statistics, measured toughness and the
// morphology label), written to OUTDIR/metrics.json and OUTDIR/metrics.csv.

#include <filesystem>

#include "io/scenario.hpp"
#include "validation/setup.hpp"

namespace tearlab::app {

/// The harness's plain geometry of a scenario.
validation::Setup validation_setup(const io::Scenario& s);

/// Analyses `out_dir` (which holds scenario.resolved.toml); prints a summary unless quiet.
int cmd_analyse(const std::filesystem::path& out_dir, bool quiet);

}  // namespace tearlab::app
