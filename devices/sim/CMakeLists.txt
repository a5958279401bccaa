# devices/sim: the simulated world, its camera, LIDAR and base, and scenario files.
find_package(tomlplusplus REQUIRED)
add_library(idog_sim random_world.cpp scenario.cpp sim_base.cpp sim_camera.cpp sim_lidar.cpp synthetic_corridor.cpp world.cpp)
target_include_directories(idog_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_sim PUBLIC idog_nav_core idog_opencv PRIVATE idog_toml_reader tomlplusplus::tomlplusplus idog_warnings)
