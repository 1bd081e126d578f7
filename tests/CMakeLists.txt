# Test suite: one GoogleTest executable per module, discovered by ctest.
include(GoogleTest)

# Labels for the tests that gtest_discover_tests finds in target NAME (its PROPERTIES option passes
# a list of labels on as separate words, so that only the first would stick): a script run by
# ctest after the discovery script sets LABELS, the whole list, on each test of NAME_TESTS.
function(tearlab_label_discovered_tests name labels)
  set(script "${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake")
  file(WRITE "${script}"
       "foreach(t IN LISTS ${name}_TESTS)\n  set_tests_properties(\"\${t}\" PROPERTIES LABELS \"${labels}\")\nendforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${script}")
endfunction()

# tearlab_add_test(NAME SOURCES... LIBS ... [LABELS ...] [TIMEOUT seconds, default 900])
function(tearlab_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 900)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main tearlab_warnings tearlab_flags)
  target_compile_definitions(${name} PRIVATE TEARLAB_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../data"
                                             TEARLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${T_TIMEOUT})
  tearlab_label_discovered_tests(${name} "${T_LABELS}")
endfunction()

foreach(dir io meshing contact app lattice fem validation)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
