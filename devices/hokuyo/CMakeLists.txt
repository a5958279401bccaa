# devices/hokuyo: the SCIP 2.0 codec (pure).
add_library(idog_hokuyo scip_codec.cpp)
target_include_directories(idog_hokuyo PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_hokuyo PUBLIC idog_nav_core PRIVATE idog_warnings)
