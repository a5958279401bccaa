# devices/create: the iRobot Create Open Interface codec (pure).
add_library(idog_create oi_codec.cpp)
target_include_directories(idog_create PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_create PUBLIC idog_nav_core PRIVATE idog_warnings)
