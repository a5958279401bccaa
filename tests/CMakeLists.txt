find_package(GTest REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IDOG_SNDFILE REQUIRED IMPORTED_TARGET sndfile)
include(GoogleTest)

# Device emulators on pseudo-terminals (used by the driver tests and as standalone programs).
add_library(idog_emulators emulators/create_emulator.cpp emulators/pty.cpp emulators/urg_emulator.cpp
                           emulators/v4l2_emulator.cpp)
target_include_directories(idog_emulators PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_emulators PUBLIC idog_hokuyo idog_create idog_camera Boost::headers util PRIVATE idog_warnings)
add_executable(create_emulator emulators/create_emulator_main.cpp)
target_link_libraries(create_emulator PRIVATE idog_emulators idog_warnings)
add_executable(urg_emulator emulators/urg_emulator_main.cpp)
target_link_libraries(urg_emulator PRIVATE idog_emulators idog_warnings)

# Pure algorithm tests, one program per part of nav_core, each linking only its part (and the
# simulator's drawn corridors or the test support where a test draws its images with them).
add_executable(nav_vision_tests
  nav_core/vision/edge_segments_test.cpp
  nav_core/vision/image_line_test.cpp
  nav_core/vision/segment_refine_test.cpp
  nav_core/vision/vanishing_point_test.cpp
  nav_core/vision/vp_stages_test.cpp
  nav_core/vision/kernels/gaussian_blur_test.cpp
  nav_core/vision/kernels/gray_bgr_test.cpp
  nav_core/vision/kernels/resize_linear_test.cpp
)
target_link_libraries(nav_vision_tests PRIVATE idog_nav_vision idog_sim idog_test_support
                                               GTest::gtest_main idog_warnings)
gtest_discover_tests(nav_vision_tests DISCOVERY_TIMEOUT 60)
add_executable(nav_laser_tests nav_core/laser/laser_test.cpp nav_core/laser/local_grid_test.cpp
                               nav_core/laser/openings_test.cpp)
target_link_libraries(nav_laser_tests PRIVATE idog_nav_laser idog_test_support GTest::gtest_main
                                              idog_warnings)
if(EXISTS "${IDOG_SHARED_DIR}/data/lidar/freiburg-079/freiburg-079-corrected.log")
  target_compile_definitions(nav_laser_tests PRIVATE IDOG_LIDAR_DIR="${IDOG_SHARED_DIR}/data/lidar")
endif()
gtest_discover_tests(nav_laser_tests DISCOVERY_TIMEOUT 60)
add_executable(nav_guide_tests nav_core/guide/control_test.cpp nav_core/guide/free_space_test.cpp
                               nav_core/guide/passing_test.cpp
                               nav_core/guide/passing_controller_test.cpp
                               nav_core/guide/user_returns_test.cpp
                               nav_core/guide/user_room_test.cpp
                               nav_core/guide/turn_round_test.cpp)
target_link_libraries(nav_guide_tests PRIVATE idog_nav_guide GTest::gtest_main idog_warnings)
gtest_discover_tests(nav_guide_tests DISCOVERY_TIMEOUT 60)
add_executable(nav_localize_tests nav_core/localize/localizer_test.cpp)
target_link_libraries(nav_localize_tests PRIVATE idog_nav_localize idog_sim GTest::gtest_main
                                                 idog_warnings)
if(EXISTS "${IDOG_SHARED_DIR}/data/maps/intel.yaml")
  target_compile_definitions(nav_localize_tests PRIVATE IDOG_LIDAR_DIR="${IDOG_SHARED_DIR}/data/lidar"
                                                        IDOG_MAPS_DIR="${IDOG_SHARED_DIR}/data/maps")
endif()
gtest_discover_tests(nav_localize_tests DISCOVERY_TIMEOUT 60)
add_executable(nav_route_tests nav_core/route/route_planner_test.cpp)
target_link_libraries(nav_route_tests PRIVATE idog_nav_route idog_sim GTest::gtest_main idog_warnings)
if(EXISTS "${IDOG_SHARED_DIR}/data/maps/intel.yaml")
  target_compile_definitions(nav_route_tests PRIVATE IDOG_MAPS_DIR="${IDOG_SHARED_DIR}/data/maps")
endif()
gtest_discover_tests(nav_route_tests DISCOVERY_TIMEOUT 60)
add_executable(nav_safety_tests nav_core/safety/envelope_test.cpp nav_core/safety/supervisor_test.cpp)
target_link_libraries(nav_safety_tests PRIVATE idog_nav_safety GTest::gtest_main idog_warnings)
gtest_discover_tests(nav_safety_tests DISCOVERY_TIMEOUT 60)

# Gestures, commands, messages, announcements, haptics.
add_executable(access_tests accessibility/announcer_test.cpp accessibility/device_voice_test.cpp accessibility/gestures_test.cpp accessibility/guide_voice_test.cpp accessibility/handle_test.cpp)
target_link_libraries(access_tests PRIVATE idog_access GTest::gtest_main idog_warnings)
gtest_discover_tests(access_tests DISCOVERY_TIMEOUT 60)

# Speech (espeak-ng), earcons and the audio sinks; the worker has its own program because
# espeak-ng allows one instance per process.
add_executable(speech_tests accessibility/speech_test.cpp)
target_link_libraries(speech_tests PRIVATE idog_access idog_audio GTest::gtest_main idog_warnings)
target_compile_definitions(speech_tests PRIVATE IDOG_SOUNDS_DIR="${PROJECT_SOURCE_DIR}/sounds"
                                               IDOG_LANG_DIR="${PROJECT_SOURCE_DIR}/lang")
gtest_discover_tests(speech_tests DISCOVERY_TIMEOUT 60)
add_executable(speech_worker_tests accessibility/speech_worker_test.cpp)
target_link_libraries(speech_worker_tests PRIVATE idog_access idog_audio GTest::gtest_main idog_warnings)
target_compile_definitions(speech_worker_tests PRIVATE IDOG_SOUNDS_DIR="${PROJECT_SOURCE_DIR}/sounds")
gtest_discover_tests(speech_worker_tests DISCOVERY_TIMEOUT 60)

# The simulated devices and scenario files.
add_executable(devices_tests devices/camera_rows_test.cpp devices/camera_test.cpp devices/mjpeg_avi_test.cpp devices/v4l2_camera_test.cpp devices/map_world_test.cpp devices/oi_codec_test.cpp devices/sim_test.cpp)
target_link_libraries(devices_tests PRIVATE idog_sim idog_create idog_camera idog_emulators idog_test_support idog_opencv_io GTest::gtest_main idog_warnings)
if(EXISTS "${IDOG_SHARED_DIR}/data/maps/intel.yaml")
  target_compile_definitions(devices_tests PRIVATE IDOG_MAPS_DIR="${IDOG_SHARED_DIR}/data/maps" IDOG_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
endif()
gtest_discover_tests(devices_tests DISCOVERY_TIMEOUT 60)

# Device codecs against the specs' worked examples and the real captures in ../shared/data.
if(EXISTS "${IDOG_SHARED_DIR}/data/lidar/mines-urg04lx/exp1.dat")
  add_executable(codec_tests devices/scip_codec_test.cpp)
  target_link_libraries(codec_tests PRIVATE idog_hokuyo GTest::gtest_main idog_warnings)
  target_compile_definitions(codec_tests PRIVATE IDOG_LIDAR_DIR="${IDOG_SHARED_DIR}/data/lidar")
  gtest_discover_tests(codec_tests DISCOVERY_TIMEOUT 60)

  # Drivers end to end against the emulators on pseudo-terminals.
  add_executable(driver_tests devices/create_driver_test.cpp devices/urg_driver_test.cpp)
  target_link_libraries(driver_tests PRIVATE idog_hokuyo idog_create idog_emulators GTest::gtest_main idog_warnings)
  target_compile_definitions(driver_tests PRIVATE IDOG_LIDAR_DIR="${IDOG_SHARED_DIR}/data/lidar")
  gtest_discover_tests(driver_tests DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)
elseif(DEFINED ENV{CI})
  message(FATAL_ERROR "CI run without the real laser data in ${IDOG_SHARED_DIR}/data/lidar")
endif()

# idog run end to end (the simulated world; the real drivers on the emulators).
add_executable(run_tests app/run_test.cpp app/guardian_test.cpp)
target_link_libraries(run_tests PRIVATE idog_emulators idog_sim idog_create idog_test_support idog_opencv_io ${IDOG_OPENCV_videoio}
                                        PkgConfig::IDOG_SNDFILE nlohmann_json::nlohmann_json GTest::gtest_main idog_warnings)
target_compile_definitions(run_tests PRIVATE IDOG_BINARY="$<TARGET_FILE:idog>"
                           IDOG_SOUNDS_DIR="${PROJECT_SOURCE_DIR}/sounds"
                           IDOG_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/config/scenarios")
add_dependencies(run_tests idog)
gtest_discover_tests(run_tests DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)

# The bus and the modules in one process (the robot module on the Create emulator).
add_executable(modules_tests app/modules_test.cpp app/floor_plan_modules_test.cpp)
target_link_libraries(modules_tests PRIVATE idog_app_commands idog_emulators GTest::gtest_main idog_warnings)
if(EXISTS "${IDOG_SHARED_DIR}/data/maps/intel.yaml")
  target_compile_definitions(modules_tests PRIVATE IDOG_LIDAR_DIR="${IDOG_SHARED_DIR}/data/lidar"
                                                   IDOG_MAPS_DIR="${IDOG_SHARED_DIR}/data/maps"
                                                   IDOG_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
endif()
gtest_discover_tests(modules_tests DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)

# The live view: a WebSocket client against the view module on loopback.
add_executable(view_tests app/view_test.cpp)
target_link_libraries(view_tests PRIVATE idog_app_commands idog_lcm nlohmann_json::nlohmann_json GTest::gtest_main idog_warnings)
gtest_discover_tests(view_tests DISCOVERY_TIMEOUT 60)

# The live view's page in headless Chromium (Debian's chromium; puppeteer-core and axe-core from
# npm, in tests/browser/node_modules, installed by scripts/install-deps).
find_program(IDOG_NODE node)
if(IDOG_NODE AND EXISTS /usr/bin/chromium AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/browser/node_modules/puppeteer-core)
  add_test(NAME view_page_in_chromium
           COMMAND ${IDOG_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/view_page_test.js
                   --idog $<TARGET_FILE:idog> --chromium /usr/bin/chromium
                   --screenshot ${CMAKE_BINARY_DIR}/view-page.png)
  set_tests_properties(view_page_in_chromium PROPERTIES RUN_SERIAL TRUE TIMEOUT 240)
elseif(DEFINED ENV{CI})
  message(FATAL_ERROR "CI run without node, /usr/bin/chromium or tests/browser/node_modules: run scripts/install-deps")
else()
  message(WARNING "No node, Chromium or tests/browser/node_modules: the live view's browser test "
                  "is not run (scripts/install-deps installs them)")
endif()

# Bytes from the LCM bus checked before any decoder sees them (pure, no sockets).
add_executable(lcm_wire_tests app/lcm_wire_test.cpp app/lcm_udpm_test.cpp)
target_link_libraries(lcm_wire_tests PRIVATE idog_lcm idog_app_commands GTest::gtest_main idog_warnings)
gtest_discover_tests(lcm_wire_tests DISCOVERY_TIMEOUT 60)

# The LCM bus and the daemons, each test in a private network namespace (tests/netns-run).
add_executable(lcm_tests app/lcm_test.cpp app/lcm_daemons_test.cpp app/lcm_robot_test.cpp)
target_link_libraries(lcm_tests PRIVATE idog_lcm idog_app_commands idog_emulators idog_test_support GTest::gtest_main idog_warnings)
target_compile_definitions(lcm_tests PRIVATE IDOG_BINARY="$<TARGET_FILE:idog>"
                           IDOG_SOUNDS_DIR="${PROJECT_SOURCE_DIR}/sounds"
                           IDOG_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/config/scenarios")
set_target_properties(lcm_tests PROPERTIES CROSSCOMPILING_EMULATOR ${CMAKE_CURRENT_SOURCE_DIR}/netns-run)
add_dependencies(lcm_tests idog)
gtest_discover_tests(lcm_tests DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)

# Closed-loop runs of every shipped scenario.
add_executable(sim_scenario_tests app/sim_scenarios_test.cpp app/junctions_test.cpp)
target_link_libraries(sim_scenario_tests PRIVATE idog_app_commands idog_opencv_io GTest::gtest_main idog_warnings)
target_compile_definitions(sim_scenario_tests PRIVATE IDOG_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/config/scenarios")
gtest_discover_tests(sim_scenario_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The idog vp command, called in-process and as the real program.
add_executable(app_tests app/calibrate_test.cpp app/config_test.cpp app/keygen_test.cpp
                         app/journal_test.cpp app/language_test.cpp app/log_limiter_test.cpp
                         app/recorder_test.cpp app/paths_test.cpp app/places_test.cpp
                         app/vp_command_test.cpp)
target_link_libraries(app_tests PRIVATE idog_app_commands idog_test_support idog_opencv_io
                                        nlohmann_json::nlohmann_json GTest::gtest_main idog_warnings)
target_compile_definitions(app_tests PRIVATE IDOG_BINARY="$<TARGET_FILE:idog>" IDOG_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
if(EXISTS "${IDOG_SHARED_DIR}/data/maps/intel.yaml")
  target_compile_definitions(app_tests PRIVATE IDOG_MAPS_DIR="${IDOG_SHARED_DIR}/data/maps")
endif()
add_dependencies(app_tests idog)
gtest_discover_tests(app_tests DISCOVERY_TIMEOUT 60)

# Accuracy on real photographs, read from ../shared/data (never copied into the repository).
set(IDOG_YORK_URBAN_DIR "${IDOG_SHARED_DIR}/data/vp/york_urban")
if(EXISTS "${IDOG_YORK_URBAN_DIR}/gt.csv")
  add_executable(york_urban_tests nav_core/vision/york_urban_accuracy_test.cpp)
  target_link_libraries(york_urban_tests PRIVATE idog_nav_core idog_test_support idog_opencv_io
                                                 GTest::gtest_main idog_warnings)
  target_compile_definitions(york_urban_tests PRIVATE IDOG_YORK_URBAN_DIR="${IDOG_YORK_URBAN_DIR}")
  gtest_discover_tests(york_urban_tests DISCOVERY_TIMEOUT 60)
elseif(DEFINED ENV{CI})
  message(FATAL_ERROR "CI run without the real data: ${IDOG_YORK_URBAN_DIR}/gt.csv is missing")
else()
  message(WARNING "No real data at ${IDOG_SHARED_DIR}/data: the York Urban accuracy tests are "
                  "not built. Set -DIDOG_SHARED_DIR=... to the folder holding data/.")
endif()

if(IDOG_FUZZ)
  add_subdirectory(fuzz)
endif()

# The installed program from / (cmake --install into a fresh prefix): its data found from its
# own place, a user's config before the shipped one, relative paths from the config's folder.
# The release build's, as the package's: what is installed is what ships (under the sanitizers
# it took 75 s of the suite, alone, for the same files).
if(NOT IDOG_SANITIZE)
  add_test(NAME installed_from_root
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/installed-from-root.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(installed_from_root PROPERTIES RUN_SERIAL TRUE TIMEOUT 600)
endif()

# The Debian package (cpack -G DEB) of the release build, unpacked and run from /; not for the
# sanitizer build, whose binaries are not what ships.
find_program(IDOG_DPKG_DEB dpkg-deb)
if(NOT IDOG_SANITIZE AND IDOG_DPKG_DEB)
  add_test(NAME debian_package
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/debian-package.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(debian_package PROPERTIES RUN_SERIAL TRUE TIMEOUT 600)
endif()
