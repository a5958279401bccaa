# devices/common: reading typed TOML tables with line numbers (config and scenarios).
find_package(tomlplusplus REQUIRED)
add_library(idog_toml_reader small_file.cpp toml_reader.cpp)
target_include_directories(idog_toml_reader PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_toml_reader PUBLIC tomlplusplus::tomlplusplus idog_opencv PRIVATE idog_warnings)

find_package(Boost 1.74 REQUIRED)
add_library(idog_serial serial.cpp)
target_include_directories(idog_serial PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_serial PUBLIC Boost::headers PRIVATE idog_warnings)
