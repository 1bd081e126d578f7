# The command-line front end, run as a user would: exit codes, messages, output layout.
tearlab_add_test(test_app
  SOURCES test_cli.cpp test_resume.cpp test_blowup.cpp test_shell.cpp
  LIBS tearlab::io ${VTK_LIBRARIES}
  LABELS app)
target_compile_definitions(test_app PRIVATE TEARLAB_BIN="$<TARGET_FILE:tearlab>")
add_dependencies(test_app tearlab)

# End-to-end runs of the paper's scenarios at reduced size (minutes).
tearlab_add_test(test_scenarios
  SOURCES test_scenarios.cpp
  LIBS tearlab::io
  LABELS scenario
  TIMEOUT 2400)
target_compile_definitions(test_scenarios PRIVATE TEARLAB_BIN="$<TARGET_FILE:tearlab>")
add_dependencies(test_scenarios tearlab)
