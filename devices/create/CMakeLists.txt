# devices/create: the iRobot Create Open Interface codec (pure) and driver (Boost.Asio).
find_package(Boost 1.74 REQUIRED)
add_library(idog_create crash_stop.cpp create_driver.cpp oi_codec.cpp)
target_include_directories(idog_create PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_create PUBLIC idog_nav_core Boost::headers PRIVATE idog_serial idog_warnings)
