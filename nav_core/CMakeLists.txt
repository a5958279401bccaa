# nav_core: the pure algorithms (DESIGN.md). OpenCV core/imgproc and Eigen only.
add_library(idog_nav_core
  edge_segments.cpp
  image_line.cpp
  vanishing_point.cpp
  vanishing_point_options.cpp
  vp_overlay.cpp
  vp_stages.cpp
)
target_include_directories(idog_nav_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_nav_core PUBLIC idog_opencv Eigen3::Eigen PRIVATE idog_warnings)
