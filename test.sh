#!/usr/bin/env bash
# ./test.sh [ctest options]
# Installs missing Debian packages, builds tearlab (Release, build/) and runs the test suite
# (ctest, with the options given), then the reliability checks:
#   scripts/fuzz.sh      the scenario parser under libFuzzer + ASan/UBSan (build-fuzz/), for
#                        $TEARLAB_FUZZ_SECONDS seconds (default here 30);
#   scripts/sanitize.sh  the test suite but the label `scenario` under ASan/UBSan (build-asan/).
# TEARLAB_QUICK=1 skips the two (ctest only). Every stage runs; the exit code is non-zero when
# any failed, and the last line says which, with the time of each.
set -euo pipefail
cd "$(dirname "$0")"
./scripts/install_deps.sh
./scripts/build.sh

failed=()
times=()
stage() {  # stage NAME COMMAND...
  local name=$1 t0 rc=0
  shift
  t0=$(date +%s)
  "$@" || rc=$?
  times+=("$name $(($(date +%s) - t0)) s")
  [ "$rc" -eq 0 ] || failed+=("$name")
}
stage ctest bash -c 'cd build && exec ctest --output-on-failure -j2 "$@"' ctest "$@"
if [ "${TEARLAB_QUICK:-0}" != "1" ]; then
  stage fuzz ./scripts/fuzz.sh "${TEARLAB_FUZZ_SECONDS:-30}"
  stage sanitize ./scripts/sanitize.sh
fi
summary=$(IFS=,; echo "${times[*]}")
if [ ${#failed[@]} -ne 0 ]; then
  echo "test.sh: FAILED: ${failed[*]} (${summary//,/, })" >&2
  exit 1
fi
echo "test.sh: ok (${summary//,/, })"
