# accessibility: gestures, the command map, the message catalogue, the announcement policy and
# the haptic vocabulary (pure); speech comes with the audio devices.
find_package(tomlplusplus REQUIRED)
add_library(idog_access announcer.cpp command_map.cpp gestures.cpp haptics.cpp messages.cpp)
target_include_directories(idog_access PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_access PRIVATE tomlplusplus::tomlplusplus idog_warnings)
