# devices/hokuyo: the SCIP 2.0 codec (pure) and the URG-04LX driver (Boost.Asio).
find_package(Boost 1.74 REQUIRED)
add_library(idog_hokuyo scip_codec.cpp urg_driver.cpp)
target_include_directories(idog_hokuyo PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_hokuyo PUBLIC idog_nav_core Boost::headers PRIVATE idog_serial idog_warnings)
