# nav_core: the pure algorithms (DESIGN.md), one library per part, each with the dependencies it
# really has. No I/O, no threads, no clock reads. The arrows: vision and laser need only common;
# the guide's state machine needs common; safety needs the state machine's events; the guide
# needs laser and safety. idog_nav_core is all of them, for the program and the devices.

# common/: the commands and the results every part speaks (drive command, Status).
add_library(idog_nav_common common/drive_command.cpp)
target_include_directories(idog_nav_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_nav_common PRIVATE idog_warnings)

# vision/kernels/: the image passes, OpenCV's pixels to the bit (OpenCV core and imgproc for
# what they do not take).
add_library(idog_nav_kernels vision/kernels/gaussian_blur.cpp vision/kernels/gray_bgr.cpp
                             vision/kernels/resize_linear.cpp)
target_include_directories(idog_nav_kernels PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_nav_kernels PUBLIC idog_opencv PRIVATE idog_warnings)

# vision/: the vanishing point (paper 3.2).
add_library(idog_nav_vision
  vision/edge_segments.cpp
  vision/image_line.cpp
  vision/segment_merge.cpp
  vision/segment_refine.cpp
  vision/vanishing_point.cpp
  vision/vanishing_point_options.cpp
  vision/vp_overlay.cpp
  vision/vp_stages.cpp
)
target_include_directories(idog_nav_vision PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_nav_vision PUBLIC idog_nav_common idog_nav_kernels idog_opencv
                                      PRIVATE Eigen3::Eigen idog_warnings)

# laser/: what the scans say (paper 3.3): filters, walls, openings, people, the free space.
add_library(idog_nav_laser laser/laser_scan.cpp laser/local_grid.cpp laser/openings.cpp
                           laser/calibration.cpp laser/people_tracker.cpp
                           laser/scan_filters.cpp laser/wall_centering.cpp)
target_include_directories(idog_nav_laser PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_nav_laser PUBLIC idog_nav_common idog_opencv PRIVATE idog_warnings)

# guide/guide_state: the state machine alone (safety's supervisor feeds it events).
add_library(idog_nav_guide_state guide/guide_state.cpp)
target_include_directories(idog_nav_guide_state PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_nav_guide_state PUBLIC idog_nav_common PRIVATE idog_warnings)

# safety/: the envelope and the supervisor that holds every stop rule.
add_library(idog_nav_safety safety/safety_envelope.cpp safety/supervisor.cpp)
target_include_directories(idog_nav_safety PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_nav_safety PUBLIC idog_nav_common idog_nav_guide_state idog_opencv
                                      PRIVATE idog_warnings)

# guide/: the line of travel, the way past, turns and control (paper 3.4).
add_library(idog_nav_guide guide/free_space.cpp guide/guide_controller.cpp guide/guide_turns.cpp
                           guide/turn_round.cpp
                           guide/user_returns.cpp guide/user_room.cpp
                           guide/passing.cpp
                           guide/pid.cpp guide/steady_bearing.cpp)
target_include_directories(idog_nav_guide PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_nav_guide PUBLIC idog_nav_common idog_nav_laser idog_nav_safety
                                            idog_nav_guide_state idog_opencv
                                     PRIVATE idog_warnings)

# localize/: where iDog is on the building's floor plan (Monte Carlo localization).
add_library(idog_nav_localize localize/floor_plan.cpp localize/likelihood_field.cpp
                              localize/monte_carlo_localizer.cpp localize/motion_model.cpp)
target_include_directories(idog_nav_localize PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_nav_localize PUBLIC idog_nav_common idog_opencv PRIVATE idog_warnings)

# route/: the way to a place on the floor plan, and its turns.
add_library(idog_nav_route route/route_planner.cpp)
target_include_directories(idog_nav_route PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_nav_route PUBLIC idog_nav_common idog_nav_localize idog_opencv
                                     PRIVATE idog_warnings)

add_library(idog_nav_core INTERFACE)
target_link_libraries(idog_nav_core INTERFACE idog_nav_common idog_nav_kernels idog_nav_vision
                                              idog_nav_laser idog_nav_guide_state idog_nav_safety
                                              idog_nav_guide idog_nav_localize idog_nav_route
                                              Eigen3::Eigen)

# The edge detector's per-pixel passes, the merge's box tests and the candidates' scores are
# written to be vectorised (vision/kernels/vector_clones.hpp); g++ -O2 only vectorises loops it
# is sure pay, so let it weigh them.
set_source_files_properties(vision/edge_segments.cpp vision/kernels/gaussian_blur.cpp
  vision/kernels/resize_linear.cpp vision/segment_merge.cpp vision/vanishing_point.cpp
  PROPERTIES COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-ftree-vectorize;-fvect-cost-model=dynamic>")
