tearlab_add_test(test_io
  SOURCES test_scenario.cpp test_output.cpp
  LIBS tearlab::io ${VTK_LIBRARIES}
  LABELS io)
