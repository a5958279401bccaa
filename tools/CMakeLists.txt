# Developer tools: the README's sample image and the York Urban accuracy measurement.
add_library(idog_test_support STATIC
  ${PROJECT_SOURCE_DIR}/tests/support/spawn.cpp
  ${PROJECT_SOURCE_DIR}/tests/support/york_urban.cpp)
target_include_directories(idog_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_test_support PUBLIC idog_opencv PRIVATE idog_warnings)

add_executable(make_sample_corridor make_sample_corridor.cpp)
target_link_libraries(make_sample_corridor PRIVATE idog_sim idog_opencv_io idog_warnings)

add_executable(vp_accuracy vp_accuracy.cpp)
target_link_libraries(vp_accuracy PRIVATE idog_app_commands idog_nav_core idog_test_support idog_opencv_io idog_warnings)

add_executable(make_earcons make_earcons.cpp)
target_link_libraries(make_earcons PRIVATE idog_access idog_audio idog_warnings)

add_executable(speech_figures speech_figures.cpp)
target_link_libraries(speech_figures PRIVATE idog_access idog_audio idog_warnings)
