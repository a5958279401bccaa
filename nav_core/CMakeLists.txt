# nav_core: the pure algorithms (DESIGN.md). OpenCV core/imgproc and Eigen only.
add_library(idog_nav_core
  drive_command.cpp
  edge_segments.cpp
  gaussian_blur.cpp
  gray_bgr.cpp
  guide_controller.cpp
  guide_state.cpp
  guide_turns.cpp
  image_line.cpp
  laser_scan.cpp
  openings.cpp
  passing.cpp
  people_tracker.cpp
  pid.cpp
  resize_linear.cpp
  safety_envelope.cpp
  segment_merge.cpp
  segment_refine.cpp
  steady_bearing.cpp
  supervisor.cpp
  scan_filters.cpp
  vanishing_point.cpp
  vanishing_point_options.cpp
  vp_overlay.cpp
  vp_stages.cpp
  wall_centering.cpp
)
target_include_directories(idog_nav_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_nav_core PUBLIC idog_opencv Eigen3::Eigen PRIVATE idog_warnings)
# The edge detector's per-pixel passes, the merge's box tests and the candidates' scores are
# written to be vectorised (issue 14, nav_core/vector_clones.hpp); g++ -O2 only vectorises loops
# it is sure pay, so let it weigh them.
set_source_files_properties(edge_segments.cpp gaussian_blur.cpp resize_linear.cpp segment_merge.cpp
  vanishing_point.cpp
  PROPERTIES COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-ftree-vectorize;-fvect-cost-model=dynamic>")
