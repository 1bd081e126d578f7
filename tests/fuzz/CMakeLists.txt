# libFuzzer target of the scenario parser (TEARLAB_FUZZ=ON, clang++; run by scripts/fuzz.sh).
add_executable(fuzz_scenario fuzz_scenario.cpp)
target_link_libraries(fuzz_scenario PRIVATE tearlab_scenario tearlab_warnings tearlab_flags)
target_link_options(fuzz_scenario PRIVATE -fsanitize=fuzzer)
