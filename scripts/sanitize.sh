#!/usr/bin/env bash
# scripts/sanitize.sh [ctest options]
# Builds the test suite with AddressSanitizer and UBSan (TEARLAB_SANITIZE=ON, build-asan/) and
# runs ctest on it, leaving out
#   * the labels $TEARLAB_SANITIZE_EXCLUDE (a ctest label regex, default "scenario|validate|mpi"):
#     the paper scenarios; `validate.quick`, ten lattice tearing runs with a 300 s time limit each
#     that the 50-170 times slower instrumented build cannot meet; FemMpi.TwoRanks, the MPI suite
#     under `mpiexec -n 2` (600 s limit);
#   * unless TEARLAB_SANITIZE_FULL=1, the long physics tests listed in `long_tests` below, each
#     over 60 s instrumented (measured on this 2-core machine, seconds in the list, or estimated
#     from the Release time where marked); the measured ones together 3050 s of the 3615 s that
#     the rest of the suite took instrumented. What stays (~565 s of
#     test time, ~5 min on 2 cores) covers every unit and kernel test, the FD tests of every
#     force and Hessian, checkpoint/restart, the guards and the whole bad-input corpus through
#     the command line (Cli.EveryBadScenarioGivesOneLineAndExitCode2, 137 s, kept on purpose).
#     The long tests run the same kernels for longer; TEARLAB_SANITIZE_FULL=1 runs them too.
#
# Build: RelWithDebInfo at -O1 -g1 without NDEBUG (assertions, Eigen's index checks included, are
# on; the lattice and FEM kernels keep their -O3), toml++ compiled in from its headers so that
# the parser is instrumented too; -fno-sanitize-recover=undefined makes every UBSan finding
# abort. Run: ASan with leak detection (LeakSanitizer), abort_on_error, initialisation-order
# checks; UBSan halts on the first report. Any report makes its test fail, and the script
# fails. Tests that involve PETSc/MPI (label `fem`: every test of tests/fem/ initialises PETSc;
# label `petsc`: the shell problems through the command line; and the FEM runs of test_app named in
# `petsc_cli`, all of them long; label `render`: `tearlab render`, whose OpenGL driver (Mesa) keeps
# allocations until exit) run in later passes with detect_leaks=0: PETSc and Open MPI keep
# allocations until exit by design. Everywhere else leaks are errors.
# Build parallelism: $TEARLAB_BUILD_JOBS (default: all cores).
set -euo pipefail
cd "$(dirname "$0")/.."
B=build-asan
t0=$(date +%s)
./scripts/install_deps.sh
if [ ! -f "$B/build.ninja" ] && [ ! -f "$B/Makefile" ]; then
  gen=()
  command -v ninja >/dev/null 2>&1 && gen=(-G Ninja)
  cmake -S . -B "$B" "${gen[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1" -DTEARLAB_SANITIZE=ON -DTEARLAB_BENCH=OFF >/dev/null
fi
# (the build runs each test binary to list its tests: no leak checks there, PETSc is initialised)
ASAN_OPTIONS=detect_leaks=0 cmake --build "$B" -j"${TEARLAB_BUILD_JOBS:-$(nproc)}"
t1=$(date +%s)

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:check_initialization_order=1:strict_init_order=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
exclude="${TEARLAB_SANITIZE_EXCLUDE:-scenario|validate|mpi}"
long_tests=(  # instrumented seconds, measured
  Guards.BrittleBurstsNeverTripTheEnergyCheck              # 851
  FemMpi.SerialAndDistributedSolvesAgree                   # 597
  Toughness.SteadyBrittleTrouserTear                       # 328
  CompareCli.ValidateStopsAtTheTimeLimitAndResumes         # 279
  Calibration.CylindricalBendingGivesD                     # 240
  FemBenchmark.CantileverUnderEndShearMatchesSze2004       # 147
  Calibration.PlasticMomentSaturatesAtSigmaYH2Over4        # 131
  FemBenchmark.PlasticHingeOfACantileverStripAtMpOverL     # 103
  Render.FemRunGivesAPictureOfTheSheet                     # 373 (the FEM run; the render itself is short)
  Resume.InterruptedAndResumedRunEqualsTheUninterruptedOne # 85
  Calibration.UniaxialStretchGivesEhAndNu                  # 76
  FemDeletion.TensileStripBreaksAtGammaSAndUnloads         # 75
  CompareCli.ScenarioWithBothSolvers                       # 72
  FemBenchmark.CantileverRollsUpIntoACircleUnderEndRotation # 67
  # not measured instrumented: Release time x ~50 (the FEM tests above run 40-60 times slower)
  ToughnessCli.CalibratedFemTearsTheQuickBrittleCylinderWithTheLatticesToughnessAndForce # ~300 s Release
  ToughnessCli.CalibratedFemForcesOverThreeSeedsAreTheLatticesWithinFifteenPercent # 212 s Release
  Resume.InterruptedFemRunResumesToTheUninterruptedResult  # 77 s Release
  BlowUp.FemRunStopsOnAnEnergyJumpAndANonFinitePosition    # 20 s Release
  Cli.ThePlasticSmallCylinderOnARandomBandPassesTheSlitMouth # 8 s Release
  FemRestart.CheckpointedPlasticTearingStripContinuesWithinSolverTolerance # 5 s Release
  FemObstacleCourse.PinchedCylinderConvergesToFluegge      # 3 s Release
  FemObstacleCourse.FrontalDelaunayMeshesConvergeLikeRegularOnes # 4 s Release
  FemObstacleCourse.SharedGradientIsWithinTwoPercentOnEveryMeshPattern # 4 s Release
  FemObstacleCourse.SharedGradientPlatesConvergeOnEveryMeshPattern # 5 s Release
  ShellScenario.CantileverRolledUpByAnEndRotationClosesIntoACircle # 4 s Release
  ShellScenario.CantileverUnderAnEndShearFollowsSzeOnAFrontalDelaunayMesh # 9 s Release
  ShellScenario.PinchedHemisphereQuarterModelFromPhysicalPointsFollowsSze # 29 s Release
  ShellScenario.SlitAnnularPlateFollowsSzeWithinOnePercent # 64 s Release
  ShellScenario.CantileverUnderAnEndMomentOnAFrontalDelaunayMeshWithTheSharedGradient # 20 s Release
)
long_re='^$'  # matches no test name
if [ "${TEARLAB_SANITIZE_FULL:-0}" != "1" ]; then
  long_re="^($(IFS='|'; echo "${long_tests[*]}" | sed 's/\./\\./g'))\$"
fi
nolk='fem|petsc|render'
# tests in other executables that run the FEM through the command line: without leak checks too
petsc_cli='^(Resume\.InterruptedFemRun.*|BlowUp\.FemRun.*|CompareCli\.ScenarioWithBothSolvers|Cli\.ThePlasticSmallCylinderOnARandomBand.*)$'
status=0
# ctest, then a search of its log: a report of a child process that writes to the test's stderr
# and whose exit code the test does not check fails the run too
run_ctest() {
  (cd "$B" && ctest --output-on-failure -j2 "$@") || status=1
  if grep -qE "ERROR: (AddressSanitizer|LeakSanitizer)|runtime error:" "$B/Testing/Temporary/LastTest.log"; then
    echo "sanitize.sh: sanitizer reports in $B/Testing/Temporary/LastTest.log" >&2
    status=1
  fi
}
# (one -E per ctest call: ctest keeps only the last)
run_ctest -LE "$exclude|$nolk" -E "$long_re|$petsc_cli" "$@"
ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0" run_ctest -L "$nolk" -LE "$exclude" -E "$long_re" --no-tests=ignore "$@"
ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0" run_ctest -R "$petsc_cli" -LE "$exclude|$nolk" -E "$long_re" \
  --no-tests=ignore "$@"
t2=$(date +%s)
if [ "$status" -ne 0 ]; then
  echo "sanitize.sh: FAILED (see the reports above; logs in $B/Testing/Temporary/LastTest.log)" >&2
  exit 1
fi
echo "sanitize.sh: ok: build $((t1 - t0)) s, tests $((t2 - t1)) s"
