tearlab_add_test(test_validation
  SOURCES test_crack_fronts.cpp test_metrics.cpp test_analysis.cpp test_comparison.cpp test_toughness_fit.cpp
  LIBS tearlab::validation tearlab::io
  LABELS validation)

# tearlab compare / validate as a user runs them (tiny lattice runs, seconds).
tearlab_add_test(test_compare_cli
  SOURCES test_compare_cli.cpp
  LIBS tearlab::io
  LABELS validation app
  TIMEOUT 300)
target_compile_definitions(test_compare_cli PRIVATE TEARLAB_BIN="$<TARGET_FILE:tearlab>")
add_dependencies(test_compare_cli tearlab)

# The quick validation (docs/validation.md): every case of the quick plan with the lattice, two
# runs at a time, the report, and the golden references of validation/reference/ (a mismatch
# fails). About 3 minutes on 2 idle cores. Label: validate. (The FEM column:
# `tearlab validate --quick --jobs 2`, both solvers.)
add_test(NAME validate.quick
  COMMAND tearlab validate --quick --solvers lattice --jobs 2 --threads 1 --fresh --check-reference
          --case-timeout 300 --out ${CMAKE_BINARY_DIR}/validate_quick)
set_tests_properties(validate.quick PROPERTIES LABELS validate TIMEOUT 1200
                     ENVIRONMENT TEARLAB_SOURCE_DIR=${PROJECT_SOURCE_DIR})
