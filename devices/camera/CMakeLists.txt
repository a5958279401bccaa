# devices/camera: capture from a V4L2 device, a video file or an image sequence (OpenCV videoio).
add_library(idog_camera camera_source.cpp)
target_include_directories(idog_camera PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_camera PUBLIC idog_nav_core idog_opencv_io ${IDOG_OPENCV_videoio} PRIVATE idog_warnings)
