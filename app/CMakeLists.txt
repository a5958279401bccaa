add_subdirectory(lcm)

# app: the idog program. Subcommands are libraries so that tests can call them directly.
# The live view's protocol alone (pure: no sockets), for its fuzz target and the server.
add_library(idog_view_protocol view/view_protocol.cpp)
target_include_directories(idog_view_protocol PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(idog_view_protocol PUBLIC nlohmann_json::nlohmann_json PRIVATE idog_warnings)

add_library(idog_app_commands
            allocator_tuning.cpp clock.cpp config.cpp guardian.cpp language.cpp paths.cpp places.cpp
            tunables.cpp
            # The plumbing: the bus, its messages, the recorder (LCM in lcm/).
            bus/journal.cpp bus/json.cpp bus/log_limiter.cpp bus/messages.cpp bus/recorder.cpp
            # The modules and the devices they drive.
            modules/registry.cpp modules/real_devices.cpp modules/sim_devices.cpp
            modules/controller_module.cpp modules/handle_module.cpp modules/laser_module.cpp
            modules/localization_module.cpp modules/route_module.cpp
            modules/robot_module.cpp modules/speech_module.cpp modules/vision_module.cpp
            view/view_module.cpp view/view_server.cpp ${CMAKE_CURRENT_BINARY_DIR}/view/page_files.cpp
            # The command front-ends: run and daemon, sim, selftest, config, vp.
            commands/calibrate.cpp commands/config_command.cpp commands/guide_app.cpp commands/selftest.cpp
            commands/sim_command.cpp commands/sim_runner.cpp commands/spoken_exit.cpp
            commands/vp_command.cpp)

# The live view's page, built into the binary (app/view/page).
set(IDOG_PAGE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/view/page/index.html
                    ${CMAKE_CURRENT_SOURCE_DIR}/view/page/app.js
                    ${CMAKE_CURRENT_SOURCE_DIR}/view/page/style.css)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/view/page_files.cpp
                   COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/view/page_files.cpp
                           -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/view/page
                           -P ${CMAKE_CURRENT_SOURCE_DIR}/view/embed_page.cmake
                   DEPENDS ${IDOG_PAGE_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/view/embed_page.cmake
                   COMMENT "Building the live view's page into the binary")
target_include_directories(idog_app_commands PUBLIC ${PROJECT_SOURCE_DIR})
# Where the shipped data is (app/paths.hpp): the source tree for a program in this build tree;
# else share/idog beside the program's bin/, wherever the install went; else the install folder.
include(GNUInstallDirs)
file(RELATIVE_PATH IDOG_DATA_RELPATH ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/idog)
set_source_files_properties(paths.cpp PROPERTIES COMPILE_DEFINITIONS
  "IDOG_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";IDOG_BUILD_DIR=\"${PROJECT_BINARY_DIR}\";IDOG_DATA_RELPATH=\"${IDOG_DATA_RELPATH}\";IDOG_DATA_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/idog\"")
target_link_libraries(idog_app_commands PUBLIC idog_view_protocol idog_nav_core idog_sim idog_hokuyo idog_create idog_camera idog_access idog_audio idog_media_loader
                                         PRIVATE nlohmann_json::nlohmann_json idog_lcm idog_access idog_handle idog_toml_reader idog_warnings)

# `idog --version`: the release, and the commit it was built from when built from a git checkout.
find_package(Git QUIET)
set(IDOG_DESCRIBE "")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE IDOG_DESCRIBE
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(IDOG_DESCRIBE)
  set(IDOG_VERSION_TEXT "${PROJECT_VERSION} (${IDOG_DESCRIBE})")
else()
  set(IDOG_VERSION_TEXT "${PROJECT_VERSION}")
endif()
add_executable(idog main.cpp)
set_source_files_properties(main.cpp PROPERTIES COMPILE_DEFINITIONS "IDOG_VERSION=\"${IDOG_VERSION_TEXT}\"")
target_link_libraries(idog PRIVATE idog_app_commands CLI11::CLI11 idog_warnings)

include(GNUInstallDirs)
install(TARGETS idog RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/sounds ${PROJECT_SOURCE_DIR}/lang
        DESTINATION ${CMAKE_INSTALL_DATADIR}/idog)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config DESTINATION ${CMAKE_INSTALL_DATADIR}/idog
        PATTERN scenarios EXCLUDE PATTERN "*.in" EXCLUDE)
# The systemd units, made at install time for the prefix installed to (cmake --install
# --prefix, a package's /usr), where systemd looks under it (/usr/local/lib/systemd/system,
# /usr/lib/systemd/system), and a copy beside the configs.
set(IDOG_UNIT_DIR_REL lib/systemd/system CACHE STRING "Where the systemd units go, under the prefix")
install(CODE "
  set(CMAKE_INSTALL_FULL_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
  set(CMAKE_INSTALL_FULL_DATADIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}\")
  set(IDOG_UNIT_DIR \"\${CMAKE_INSTALL_PREFIX}/${IDOG_UNIT_DIR_REL}\")
  # The system config: /etc/idog for a package's /usr (Debian's place), PREFIX/etc/idog for any
  # other prefix; the simulated world until the caregiver replaces it (a conffile in the .deb).
  if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
    set(IDOG_ETC_DIR /etc/idog)
  else()
    set(IDOG_ETC_DIR \"\${CMAKE_INSTALL_PREFIX}/etc/idog\")
  endif()
  set(IDOG_DATA \"\${CMAKE_INSTALL_FULL_DATADIR}/idog\")
  configure_file(\"${PROJECT_SOURCE_DIR}/config/system-idog.toml.in\"
                 \"${PROJECT_BINARY_DIR}/installed_etc/idog.toml\" @ONLY)
  file(INSTALL \"${PROJECT_BINARY_DIR}/installed_etc/idog.toml\" DESTINATION \"\${IDOG_ETC_DIR}\")
  foreach(unit idog.service idog-daemon@.service)
    configure_file(\"${PROJECT_SOURCE_DIR}/config/systemd/\${unit}.in\"
                   \"${PROJECT_BINARY_DIR}/installed_units/\${unit}\" @ONLY)
    file(INSTALL \"${PROJECT_BINARY_DIR}/installed_units/\${unit}\" DESTINATION \"\${IDOG_UNIT_DIR}\")
    file(INSTALL \"${PROJECT_BINARY_DIR}/installed_units/\${unit}\"
         DESTINATION \"\${CMAKE_INSTALL_FULL_DATADIR}/idog/config/systemd\")
  endforeach()
")
# The scenarios. Those on a real building's floor plan read it from ../shared/data/maps in the
# source tree; installed, the floor plans go to share/idog/maps and the scenarios point there.
# The plans are made from public research laser logs (Intel, CSAIL, Freiburg 079: README): a
# packager who may not ship them turns this off, and the scenarios on them stay out too.
option(IDOG_INSTALL_FLOOR_PLANS "Install the floor plans of ../shared/data/maps and their scenarios" ON)
set(IDOG_MAPS_DIR ${IDOG_SHARED_DIR}/data/maps)
file(GLOB IDOG_SCENARIOS ${PROJECT_SOURCE_DIR}/config/scenarios/*.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${IDOG_SCENARIOS})
set(IDOG_MAP_SCENARIOS_INSTALLED OFF)
foreach(scenario ${IDOG_SCENARIOS})
  file(READ ${scenario} text)
  get_filename_component(name ${scenario} NAME)
  if(NOT text MATCHES "map = \"[^\"]*shared/data/maps/")
    install(FILES ${scenario} DESTINATION ${CMAKE_INSTALL_DATADIR}/idog/config/scenarios)
  elseif(IDOG_INSTALL_FLOOR_PLANS AND EXISTS ${IDOG_MAPS_DIR})
    string(REGEX REPLACE "map = \"[^\"]*shared/data/maps/" "map = \"../../maps/" text "${text}")
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/installed_scenarios/${name} "${text}")
    install(FILES ${CMAKE_CURRENT_BINARY_DIR}/installed_scenarios/${name}
            DESTINATION ${CMAKE_INSTALL_DATADIR}/idog/config/scenarios)
    set(IDOG_MAP_SCENARIOS_INSTALLED ON)
  endif()
endforeach()
if(IDOG_MAP_SCENARIOS_INSTALLED)
  file(GLOB IDOG_MAPS ${IDOG_MAPS_DIR}/*.yaml ${IDOG_MAPS_DIR}/*.png)
  install(FILES ${IDOG_MAPS} DESTINATION ${CMAKE_INSTALL_DATADIR}/idog/maps)
endif()
