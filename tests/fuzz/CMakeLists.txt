# libFuzzer targets (issue 15), one per kind of untrusted bytes; built with IDOG_FUZZ=ON and
# clang (scripts/test builds them in build-san, with ASan and UBSan). scripts/fuzz-regress runs
# each over its corpus once; scripts/fuzz TARGET MINUTES fuzzes one.
set(IDOG_FUZZ_TARGETS fuzz_scip fuzz_oi fuzz_text fuzz_lcm fuzz_input fuzz_view)
add_executable(fuzz_scip fuzz_scip.cpp)
target_link_libraries(fuzz_scip PRIVATE idog_hokuyo)
add_executable(fuzz_oi fuzz_oi.cpp)
target_link_libraries(fuzz_oi PRIVATE idog_create)
add_executable(fuzz_text fuzz_text.cpp)
target_link_libraries(fuzz_text PRIVATE idog_app_commands idog_sim idog_access)
add_executable(fuzz_lcm fuzz_lcm.cpp)
target_link_libraries(fuzz_lcm PRIVATE idog_lcm idog_app_commands)
add_executable(fuzz_input fuzz_input.cpp)
target_link_libraries(fuzz_input PRIVATE idog_handle idog_access)
add_executable(fuzz_view fuzz_view.cpp)
target_link_libraries(fuzz_view PRIVATE idog_view_protocol)
foreach(t ${IDOG_FUZZ_TARGETS})
  target_compile_options(${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${t} PRIVATE idog_warnings)
endforeach()
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE idog_hokuyo idog_create idog_lcm idog_app_commands
                                              idog_warnings)
