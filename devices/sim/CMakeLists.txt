# devices/sim: the simulated world, its camera, LIDAR and base, and scenario files.
find_package(tomlplusplus REQUIRED)
add_library(idog_sim camera_rows.cpp occupancy_map.cpp random_world.cpp route.cpp scenario.cpp sim_base.cpp sim_camera.cpp sim_lidar.cpp synthetic_corridor.cpp user_body.cpp world.cpp)
target_include_directories(idog_sim PUBLIC ${PROJECT_SOURCE_DIR})
find_package(yaml-cpp REQUIRED)
target_link_libraries(idog_sim PUBLIC idog_nav_core idog_opencv PRIVATE idog_media_loader yaml-cpp idog_toml_reader tomlplusplus::tomlplusplus idog_warnings)
# The camera's per-row passes are written to be vectorised (nav_core/vision/kernels/vector_clones.hpp); g++ -O2
# only vectorises loops it is sure pay, so let it weigh them.
set_source_files_properties(camera_rows.cpp PROPERTIES COMPILE_OPTIONS
  "$<$<CXX_COMPILER_ID:GNU>:-ftree-vectorize;-fvect-cost-model=dynamic>")
