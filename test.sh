#!/usr/bin/env bash
# ./test.sh [ctest options]
# Installs missing Debian packages, builds tearlab (Release, build/) and runs the test suite.
set -euo pipefail
cd "$(dirname "$0")"
./scripts/install_deps.sh
./scripts/build.sh
cd build
exec ctest --output-on-failure -j2 "$@"
