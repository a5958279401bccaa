cmake_minimum_required(VERSION 3.25)
project(idog VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(IDOG_WERROR "Treat warnings in the project's own code as errors" ON)
option(IDOG_BUILD_TESTS "Build the GoogleTest suites" ON)
option(IDOG_BUILD_BENCH "Build the Google Benchmark programs" ON)
# The sanitizer build (scripts/test runs the whole suite under it with clang): AddressSanitizer
# and UndefinedBehaviorSanitizer on every target, any finding fatal.
option(IDOG_SANITIZE "Build everything with ASan and UBSan" OFF)
# libFuzzer targets for every decoder of untrusted bytes (clang only; tests/fuzz).
option(IDOG_FUZZ "Build the libFuzzer targets" OFF)
if(IDOG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
  # Tests that count frames per second of work expect less where every access is checked.
  add_compile_definitions(IDOG_SANITIZED=1)
endif()
if(IDOG_FUZZ)
  # Coverage for the fuzzer in every library it reaches, not only in the harness.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
# Boost.Asio's epoll reactor keeps its timers in a timerfd and re-arms it with a
# timerfd_settime system call every time it has looked at them. In `idog sim` (virtual time:
# every wait is zero, the simulator polls the io_context between steps) that was 520 system
# calls a simulated second, 11 % of a 15 fps floor-plan run on this machine's VM. The select
# reactor computes its timeout from the timers instead (to the microsecond), which is all iDog
# needs with its dozen descriptors (well under select's 1024); the simulator learns the next
# timer's wait from the timers themselves (app::Timer, NextTimerWait in app/clock.hpp). Every
# translation unit must agree (the reactor's type depends on it): set for all here.
add_compile_definitions(BOOST_ASIO_DISABLE_EPOLL)
# Real data (York Urban photographs, laser logs) lives beside the repository, never in it.
set(IDOG_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Folder holding data/ and specs/")

# Warnings for the project's own targets only; third-party headers come in as SYSTEM.
add_library(idog_warnings INTERFACE)
target_compile_options(idog_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                               -Wno-sign-conversion -Wnon-virtual-dtor)
if(IDOG_WERROR)
  target_compile_options(idog_warnings INTERFACE -Werror)
  # g++ 12 at -O3 (CMAKE_BUILD_TYPE=Release) reports uninitialised members and overlapping
  # copies inside libstdc++'s std::string that are not there (its bugs 105329, 105651): kept
  # as warnings there, so that a packager's Release build does not fail on them.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(idog_warnings INTERFACE -Wno-error=maybe-uninitialized
                                                   -Wno-error=restrict)
  endif()
endif()

# OpenCV: only the modules used, found directly, so that only their Debian -dev packages are
# needed (libopencv-dev, which holds OpenCV's CMake config, pulls in every module and GUI).
find_path(IDOG_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs videoio)
  find_library(IDOG_OPENCV_${module} opencv_${module} REQUIRED)
endforeach()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

# OpenCV's headers warn under C++20; make them system headers once, here.
add_library(idog_opencv INTERFACE)
target_include_directories(idog_opencv SYSTEM INTERFACE ${IDOG_OPENCV_INCLUDE_DIR})
target_link_libraries(idog_opencv INTERFACE ${IDOG_OPENCV_core} ${IDOG_OPENCV_imgproc})
add_library(idog_opencv_io INTERFACE)
# For tests and tools that read and write files directly; the idog program loads these two
# modules only through its media plugin (devices/media/media.hpp).
target_link_libraries(idog_opencv_io INTERFACE idog_opencv ${IDOG_OPENCV_imgcodecs} ${IDOG_OPENCV_videoio})

add_subdirectory(nav_core)
add_subdirectory(devices)
add_subdirectory(accessibility)
add_subdirectory(app)
add_subdirectory(tools)

# A Debian package of what `cmake --install` installs, under /usr: `cpack -G DEB` in the build
# folder (tests/install/debian-package.sh builds one and runs it from /). Stripped (3.4 MB for
# the 121 MB of a RelWithDebInfo build's idog); the libraries it needs found by dpkg-shlibdeps.
set(CPACK_PACKAGE_NAME idog)
set(CPACK_PACKAGE_VENDOR "The iDog authors")
set(CPACK_PACKAGE_CONTACT "iDog developers <dev@idog.invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Guide robot for blind and low-vision people")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# The program stripped into the package and its debug symbols into idog-dbgsym (a .ddeb, by
# build id under /usr/lib/debug): CPack splits them itself when it does not strip first.
set(CPACK_STRIP_FILES OFF)
set(CPACK_DEBIAN_DEBUGINFO_PACKAGE ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "espeak-ng-data")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "alsa-utils")
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)
# /etc/idog/idog.toml is the caregiver's: an upgrade keeps their changes.
file(WRITE ${PROJECT_BINARY_DIR}/debian/conffiles "/etc/idog/idog.toml\n")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${PROJECT_BINARY_DIR}/debian/conffiles)
set(CPACK_GENERATOR DEB)
include(CPack)

if(IDOG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IDOG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
