find_package(benchmark REQUIRED)

add_executable(vp_bench vp_bench.cpp)
target_link_libraries(vp_bench PRIVATE idog_app_commands idog_nav_core idog_test_support idog_opencv_io
                                       benchmark::benchmark idog_warnings)
target_compile_definitions(vp_bench PRIVATE IDOG_SHARED_DIR="${IDOG_SHARED_DIR}")

add_executable(device_bench device_bench.cpp)
target_link_libraries(device_bench PRIVATE idog_hokuyo idog_create benchmark::benchmark idog_warnings)
target_compile_definitions(device_bench PRIVATE IDOG_SHARED_DIR="${IDOG_SHARED_DIR}")

add_executable(lcm_bench lcm_bench.cpp)
target_link_libraries(lcm_bench PRIVATE idog_lcm idog_app_commands benchmark::benchmark idog_warnings)

add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE idog_sim benchmark::benchmark idog_warnings)
target_compile_definitions(sim_bench PRIVATE IDOG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(vp_york vp_york.cpp)
target_link_libraries(vp_york PRIVATE idog_app_commands idog_nav_core idog_test_support idog_opencv_io
                                      idog_warnings)
target_compile_definitions(vp_york PRIVATE IDOG_SHARED_DIR="${IDOG_SHARED_DIR}")

add_executable(guide_bench guide_bench.cpp)
target_link_libraries(guide_bench PRIVATE idog_sim idog_nav_core benchmark::benchmark idog_warnings)
target_compile_definitions(guide_bench PRIVATE IDOG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(free_space_bench free_space_bench.cpp)
target_link_libraries(free_space_bench PRIVATE idog_nav_guide benchmark::benchmark idog_warnings)

add_executable(localize_bench localize_bench.cpp)
target_link_libraries(localize_bench PRIVATE idog_nav_localize idog_nav_route idog_sim benchmark::benchmark
                                             idog_warnings)
target_compile_definitions(localize_bench PRIVATE IDOG_SHARED_DIR="${IDOG_SHARED_DIR}")
