# devices/handle: the tactile handle's buttons and vibration (libevdev, evdev force feedback).
find_package(PkgConfig REQUIRED)
pkg_check_modules(IDOG_EVDEV REQUIRED IMPORTED_TARGET libevdev)
find_package(Boost 1.74 REQUIRED)
add_library(idog_handle handle_device.cpp input_events.cpp)
target_include_directories(idog_handle PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_handle PUBLIC idog_nav_core Boost::headers PkgConfig::IDOG_EVDEV PRIVATE idog_serial idog_warnings)
