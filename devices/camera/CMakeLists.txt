# devices/camera: capture from a V4L2 device, a video file or an image sequence: YUYV and
# Motion-JPEG webcams (v4l2_camera) and iDog's Motion-JPEG AVI recordings (mjpeg_avi) natively,
# the rest with OpenCV videoio in the media plugin.
add_library(idog_camera camera_source.cpp mjpeg_avi.cpp mjpeg_avi_writer.cpp v4l2_camera.cpp)
target_include_directories(idog_camera PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_camera PUBLIC idog_nav_core idog_media_loader PRIVATE idog_warnings)
