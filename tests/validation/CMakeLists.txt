tearlab_add_test(test_validation
  SOURCES test_crack_fronts.cpp test_metrics.cpp test_analysis.cpp
  LIBS tearlab::validation tearlab::io
  LABELS validation)
