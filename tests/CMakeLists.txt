# Test suite: one GoogleTest executable per module, discovered by ctest.
include(GoogleTest)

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
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
endfunction()

foreach(dir io meshing contact app lattice fem validation)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
