# devices/sim: the simulated world, its camera, LIDAR and base, and scenario files.
find_package(tomlplusplus REQUIRED)
add_library(idog_sim occupancy_map.cpp random_world.cpp route.cpp scenario.cpp sim_base.cpp sim_camera.cpp sim_lidar.cpp synthetic_corridor.cpp world.cpp)
target_include_directories(idog_sim PUBLIC ${PROJECT_SOURCE_DIR})
find_package(yaml-cpp REQUIRED)
target_link_libraries(idog_sim PUBLIC idog_nav_core idog_opencv PRIVATE idog_media_loader yaml-cpp idog_toml_reader tomlplusplus::tomlplusplus idog_warnings)
