#!/usr/bin/env bash
# ./run.sh [SCENARIO] [tearlab options]
# Installs missing Debian packages, builds tearlab (Release, build/) and runs a scenario
# (default: scenarios/brittle_cylinder_small.toml). Outputs go to out/<scenario name>/.
set -euo pipefail
cd "$(dirname "$0")"
./scripts/install_deps.sh
./scripts/build.sh
scenario="scenarios/brittle_cylinder_small.toml"
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then scenario="$1"; shift; fi
exec ./scripts/run_scenario.sh "$scenario" "$@"
