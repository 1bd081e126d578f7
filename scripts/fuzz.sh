#!/usr/bin/env bash
# scripts/fuzz.sh [SECONDS]
# Fuzzes the scenario parser (io::parse_scenario) with libFuzzer: tests/fuzz/fuzz_scenario.cpp.
#
# Configures (once) build-fuzz/ with clang++ and TEARLAB_FUZZ=ON, which builds only the parser
# (io/spec.cpp, io/scenario.cpp, with toml++ and fmt compiled in) and the fuzz target, all
# instrumented for libFuzzer, AddressSanitizer (leaks included) and UBSan (no recovery). Seeds
# the corpus from scenarios/*.toml and tests/data/bad/*.toml (plus what earlier runs kept in
# build-fuzz/corpus/), uses a dictionary of TOML syntax (tests/fuzz/toml.dict) and of the spec's
# tables, keys and choices (printed by fuzz_dict), and runs for SECONDS (default
# $TEARLAB_FUZZ_SECONDS, else 60).
#
# Fails (exit code non-zero) on any crash, exception other than io::SpecError, SpecError message
# of more than one line, resolved scenario that does not read back, leak, UB report, input that
# takes more than 10 s or memory above 2 GB. The input is then in build-fuzz/artifacts/;
# reproduce with `build-fuzz/tests/fuzz/fuzz_scenario FILE`, and once fixed add it to
# tests/data/bad/ with its "# expect-key:" line if it is a bad scenario file.
# Build parallelism: $TEARLAB_BUILD_JOBS (default: all cores).
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-${TEARLAB_FUZZ_SECONDS:-60}}"
case "$secs" in '' | *[!0-9]*) echo "fuzz.sh: SECONDS must be a whole number, got '$secs'" >&2; exit 2 ;; esac
B=build-fuzz
t0=$(date +%s)

./scripts/install_deps.sh clang libclang-rt-dev
if [ ! -f "$B/build.ninja" ] && [ ! -f "$B/Makefile" ]; then
  gen=()
  command -v ninja >/dev/null 2>&1 && gen=(-G Ninja)
  cmake -S . -B "$B" "${gen[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
    -DCMAKE_CXX_COMPILER=clang++ -DTEARLAB_FUZZ=ON >/dev/null
fi
cmake --build "$B" -j"${TEARLAB_BUILD_JOBS:-$(nproc)}" --target fuzz_scenario fuzz_dict
t1=$(date +%s)

rm -rf "$B/seeds" "$B/work"
mkdir -p "$B/seeds" "$B/corpus" "$B/artifacts" "$B/work"
for f in scenarios/*.toml; do cp "$f" "$B/seeds/scenario_$(basename "$f")"; done
for f in tests/data/bad/*.toml; do cp "$f" "$B/seeds/bad_$(basename "$f")"; done
fuzzer="$PWD/$B/tests/fuzz/fuzz_scenario"
dict="$PWD/$B/scenario.dict"
{ cat tests/fuzz/toml.dict; "$B/tests/fuzz/fuzz_dict"; } >"$dict"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
# in build-fuzz/work: relative sheet.mesh_file paths of the inputs resolve there
cd "$B/work"
status=0
"$fuzzer" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=8192 -dict="$dict" \
  -artifact_prefix="$PWD/../artifacts/" -print_final_stats=1 ../corpus ../seeds >../fuzz.log 2>&1 || status=$?
cd ../..
t2=$(date +%s)
grep -E "^(stat::number_of_executed_units|stat::new_units_added|stat::peak_rss_mb)" "$B/fuzz.log" || true
if [ "$status" -ne 0 ]; then
  tail -n 60 "$B/fuzz.log" >&2
  echo "fuzz.sh: FAILED (exit code $status): the input is in $B/artifacts/, the log in $B/fuzz.log" >&2
  exit 1
fi
echo "fuzz.sh: ok: $(ls "$B/corpus" | wc -l) inputs in the corpus; build $((t1 - t0)) s, fuzzing $((t2 - t1)) s"
