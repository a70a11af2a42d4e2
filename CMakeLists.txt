cmake_minimum_required(VERSION 3.20)
project(hddcal VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Misalignment calibration and navigation for HDD sensor units")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(HDDCAL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HDDCAL_BUILD_BENCHMARKS "Build the Google Benchmark program" ON)
option(HDDCAL_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(HDDCAL_FUZZ "Build the libFuzzer targets of the readers (clang), everything under ASan + UBSan" OFF)
option(HDDCAL_BUILD_PYTHON "Build the Python package (pybind11; Debian's /usr/bin/python3 by default)" OFF)
# The heavy third-party headers (Eigen, Ceres, fmt, nlohmann-json, CLI11, GoogleTest) parsed
# once per target instead of once per file: the build's cost on a fresh clone.
option(HDDCAL_PCH "Precompile the third-party headers per target" ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.0 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt 8 REQUIRED)
find_package(FastFloat REQUIRED)
# The error models' weighting functions are formulas read from tables (OWSG layout).
find_package(muparser 2.3 REQUIRED)
find_package(CLI11 2.0 REQUIRED)
# The reference field at a site: geodesy and spherical harmonics (Debian: libgeographiclib-dev,
# whose FindGeographicLib module sits in /usr/share/cmake/geographiclib).
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
# The calibration records: SQLite (Debian's libsqlite3), the procedures' SHA-256 by OpenSSL's libcrypto.
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# The as-built in a project's coordinates: PROJ places the path on the grid; pugixml writes
# KML and LandXML; dxflib writes DXF (Debian ships it with a pkg-config file only).
find_package(PROJ REQUIRED CONFIG)
find_package(pugixml REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(DXFLIB REQUIRED IMPORTED_TARGET dxflib)
# The driller's screen (`steer`): cpp-httplib serves the page and its server-sent events
# (Debian's, with a pkg-config file only).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(Threads REQUIRED)

add_library(hddcal_warnings INTERFACE)
target_compile_options(hddcal_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(HDDCAL_SANITIZE)
  target_compile_options(hddcal_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(hddcal_warnings INTERFACE -fsanitize=address,undefined)
endif()

if(HDDCAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HDDCAL_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Everything under ASan + UBSan (the library, the CLI, the tests: this build serves the
  # sanitizer tests too); libFuzzer's coverage instrumentation only where the fuzzers search
  # (tests/fuzz/coverage_allowlist.txt): everywhere, it made the tests twice as slow. One flag
  # for every file, as the precompiled headers need.
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined -fno-omit-frame-pointer
                      -fsanitize-coverage-allowlist=${PROJECT_SOURCE_DIR}/tests/fuzz/coverage_allowlist.txt)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(src)
add_subdirectory(apps/hddcal)
if(HDDCAL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(HDDCAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HDDCAL_BUILD_PYTHON)
  # The interpreter the module is built for: Debian's, which has numpy from apt, unless the
  # caller names another (-DPython_EXECUTABLE=...). The python3 first on PATH may lack numpy.
  if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the Python package")
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
  add_subdirectory(python)
endif()
if(HDDCAL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# --- install and the exported CMake package -------------------------------------------------
install(DIRECTORY include/hddcal DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/include/hddcal/core/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hddcal/core)
install(TARGETS hddcal EXPORT hddcalTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS hddcal_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT hddcalTargets NAMESPACE hddcal:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hddcal)
configure_package_config_file(cmake/hddcalConfig.cmake.in
  ${PROJECT_BINARY_DIR}/hddcalConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hddcal)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hddcalConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hddcalConfig.cmake ${PROJECT_BINARY_DIR}/hddcalConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hddcal)
