# tearlab::validation — metrics of a run read back from its output files (crack_path.csv,
# history.csv): crack fronts, oscillation, tongue width, petals, force period, toughness,
# morphology label; JSON and flat CSV output; the comparison of two runs (tearlab compare), golden
# reference files and the validation plan and report (tearlab validate). Knows no solver (reads files through tearlab::io).
add_library(tearlab_validation
  setup.cpp
  crack_fronts.cpp
  path_metrics.cpp
  force_metrics.cpp
  morphology.cpp
  analysis.cpp
  run_record.cpp
  comparison.cpp
  reference.cpp
  plan.cpp
  report.cpp
  toughness.cpp
)
add_library(tearlab::validation ALIAS tearlab_validation)
target_include_directories(tearlab_validation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tearlab_validation
  PUBLIC tearlab::io Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt tearlab_warnings tearlab_flags)
