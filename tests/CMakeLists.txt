# Test suite: one GoogleTest executable per module, discovered by ctest.
include(GoogleTest)

# tearlab_add_test(NAME SOURCES... LIBS ...)
function(tearlab_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main tearlab_warnings tearlab_flags)
  target_compile_definitions(${name} PRIVATE TEARLAB_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../data"
                                             TEARLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
endfunction()

foreach(dir io meshing contact app lattice fem validation)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
