# libFuzzer target of the scenario parser (TEARLAB_FUZZ=ON, clang++; run by scripts/fuzz.sh).
add_executable(fuzz_scenario fuzz_scenario.cpp)
target_link_libraries(fuzz_scenario PRIVATE tearlab_scenario tearlab_warnings tearlab_flags)
target_link_options(fuzz_scenario PRIVATE -fsanitize=fuzzer)

# The spec's part of the dictionary (tables, keys, choices), printed by scripts/fuzz.sh.
add_executable(fuzz_dict fuzz_dict.cpp)
target_link_libraries(fuzz_dict PRIVATE tearlab_scenario tearlab_warnings tearlab_flags)
