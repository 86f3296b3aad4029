cmake_minimum_required(VERSION 3.25)
project(hilemu VERSION 0.1.0 DESCRIPTION "Hardware-in-the-loop CAN bus vehicle emulator" LANGUAGES CXX)

# Layers, in dependency order (each may use only those listed before it; tests/layers checks it and
# docs/design.md explains it):
#   common     name suggestions, the error base with its exit status; knows nothing
#   can        the CAN vocabulary: frames with their bus and time, candump text, frame logs
#   dbc        DBC databases and the signal codec; knows nothing of vehicles or sockets
#   can_io     SocketCAN transport; knows nothing of vehicles or DBC
#   realtime   fixed-step loop and clocks; knows nothing of CAN or vehicles
#   emulator   vehicle models and manoeuvres; knows nothing of CAN or wall-clock time
#   hil        the HIL core: session, mapping, E2E, live runner (hil/live), record/replay (hil/replay)
#   sweep      sweeps and regression sets: many scenario cases or replays, a local pool, the report
#   tools      the `hilemu` program: thin verbs over the layers

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HILEMU_WERROR "Treat compiler warnings as errors" OFF)
option(HILEMU_BUILD_TESTS "Build the test suite" ON)
# The `vcan` tests (label vcan) need a SocketCAN kernel; tools/test runs only the release build's in
# tools/vcan-vm, so the asan preset turns them off rather than compile three executables nobody runs.
option(HILEMU_BUILD_VCAN_TESTS "Build and register the vcan tests (label vcan)" ON)
option(HILEMU_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(HILEMU_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
set(HILEMU_SANITIZERS "" CACHE STRING "Comma-separated -fsanitize= list, e.g. address,undefined")

include(cmake/hilemu_compile_options.cmake)
# Installed layout: bin/hilemu, share/hilemu/{dbc,presets,roads}, share/doc/hilemu (tools/hilemu/CMakeLists.txt).
include(GNUInstallDirs)
set(HILEMU_INSTALL_DATADIR "${CMAKE_INSTALL_DATADIR}/hilemu")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(common)
add_subdirectory(can)
add_subdirectory(dbc)
add_subdirectory(can_io)
add_subdirectory(realtime)
add_subdirectory(emulator)
add_subdirectory(emulator/manoeuvres)  # offline manoeuvres: part of the emulator layer, on top of the model
add_subdirectory(hil)
add_subdirectory(sweep)
add_subdirectory(tools)

if(HILEMU_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
include(cmake/hilemu_unity_build.cmake)  # the sources an asan (unity) build compiles on their own

# `cpack -G DEB` in the build tree: a Debian package of what `cmake --install` puts in place, under /usr.
# Its dependencies are the runtime libraries hilemu links, found by dpkg-shlibdeps (dpkg-dev).
set(HILEMU_PACKAGE_MAINTAINER "hilemu developers <hilemu@invalid>"
    CACHE STRING "Maintainer field of the Debian package (Name <email>)")
set(CPACK_PACKAGE_NAME hilemu)
set(CPACK_PACKAGE_VENDOR "hilemu developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${HILEMU_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION electronics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "can-utils")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_GENERATOR DEB)
include(CPack)
