# devices/audio: ALSA playback and WAV file output.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IDOG_SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(IDOG_ALSA REQUIRED IMPORTED_TARGET alsa)
add_library(idog_audio alsa_sink.cpp wav_sink.cpp)
target_include_directories(idog_audio PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_audio PUBLIC PkgConfig::IDOG_SNDFILE PkgConfig::IDOG_ALSA idog_nav_core PRIVATE idog_warnings)
