# accessibility: gestures, the command map, the message catalogue, the announcement policy and
# the haptic vocabulary (pure), and speech (espeak-ng) with earcons, played through devices/audio.
find_package(tomlplusplus REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IDOG_ESPEAK REQUIRED IMPORTED_TARGET espeak-ng)
add_library(idog_access announcer.cpp button_map.cpp command_map.cpp device_voice.cpp guide_voice.cpp keyboard.cpp earcons.cpp gestures.cpp haptics.cpp messages.cpp
                        speech_synth.cpp speech_worker.cpp)
target_include_directories(idog_access PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_access PUBLIC idog_nav_core idog_audio idog_handle
                                  PRIVATE tomlplusplus::tomlplusplus idog_toml_reader PkgConfig::IDOG_ESPEAK idog_warnings)
