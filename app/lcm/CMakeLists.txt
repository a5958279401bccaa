# The LCM bus (issue: distributed modules). lcm-gen makes the C++ types from the schemas at
# build time; liblcm is linked directly (its pkg-config file needs glib's -dev package).
file(GLOB IDOG_LCM_SCHEMAS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/schemas/*.lcm)
set(IDOG_LCM_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(IDOG_LCM_HEADERS)
foreach(schema ${IDOG_LCM_SCHEMAS})
  get_filename_component(type ${schema} NAME_WE)
  list(APPEND IDOG_LCM_HEADERS ${IDOG_LCM_GEN_DIR}/idog_lcm/${type}.hpp)
endforeach()
find_package(Boost 1.74 REQUIRED)
find_program(IDOG_LCM_GEN lcm-gen REQUIRED)
add_custom_command(OUTPUT ${IDOG_LCM_HEADERS}
                   COMMAND ${IDOG_LCM_GEN} -x --cpp-hpath ${IDOG_LCM_GEN_DIR} ${IDOG_LCM_SCHEMAS}
                   DEPENDS ${IDOG_LCM_SCHEMAS}
                   COMMENT "lcm-gen: C++ types for the iDog LCM messages")
add_custom_target(idog_lcm_gen DEPENDS ${IDOG_LCM_HEADERS})
add_library(idog_lcm_types INTERFACE)
add_dependencies(idog_lcm_types idog_lcm_gen)
target_include_directories(idog_lcm_types SYSTEM INTERFACE ${IDOG_LCM_GEN_DIR})

find_library(IDOG_LCM_LIB lcm REQUIRED)
find_path(IDOG_LCM_INCLUDE lcm/lcm-cpp.hpp REQUIRED)
find_library(IDOG_SODIUM_LIB sodium REQUIRED)
find_path(IDOG_SODIUM_INCLUDE sodium.h REQUIRED)

add_library(idog_lcm auth.cpp convert.cpp lcm_transport.cpp receive.cpp udpm.cpp wire.cpp)
target_include_directories(idog_lcm PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(idog_lcm SYSTEM PUBLIC ${IDOG_LCM_INCLUDE} ${IDOG_SODIUM_INCLUDE})
target_link_libraries(idog_lcm PUBLIC idog_lcm_types idog_nav_core idog_access idog_opencv
                                      ${IDOG_LCM_LIB} ${IDOG_SODIUM_LIB} Boost::headers
                               PRIVATE idog_toml_reader idog_warnings)
