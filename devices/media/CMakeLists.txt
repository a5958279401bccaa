# devices/media: OpenCV's imgcodecs and videoio in a plugin loaded on first use (media.hpp).
add_library(idog_media MODULE media_plugin.cpp)
target_include_directories(idog_media PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_media PRIVATE idog_opencv ${IDOG_OPENCV_imgcodecs} ${IDOG_OPENCV_videoio}
                                         idog_warnings)
set_target_properties(idog_media PROPERTIES PREFIX "lib" OUTPUT_NAME idog_media
                                            CXX_VISIBILITY_PRESET hidden)

include(GNUInstallDirs)
file(RELATIVE_PATH IDOG_MEDIA_INSTALL_RELPATH ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/idog/libidog_media.so)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IDOG_TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
add_library(idog_media_loader media.cpp jpeg.cpp)
target_include_directories(idog_media_loader PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_media_loader PUBLIC idog_opencv PRIVATE ${CMAKE_DL_LIBS} PkgConfig::IDOG_TURBOJPEG
                                                             idog_warnings)
target_compile_definitions(idog_media_loader PRIVATE
                           IDOG_MEDIA_BUILD_PATH="$<TARGET_FILE:idog_media>"
                           IDOG_MEDIA_INSTALL_RELPATH="${IDOG_MEDIA_INSTALL_RELPATH}")
add_dependencies(idog_media_loader idog_media)
install(TARGETS idog_media LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/idog)
