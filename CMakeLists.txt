cmake_minimum_required(VERSION 3.25)
project(granjump VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(GRANJUMP_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(GRANJUMP_TOP_LEVEL ON)
endif()
option(GRANJUMP_BUILD_TESTS "Build the test suite" ${GRANJUMP_TOP_LEVEL})
option(GRANJUMP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${GRANJUMP_TOP_LEVEL})
option(GRANJUMP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRANJUMP_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; implies GRANJUMP_SANITIZE)" OFF)
if(GRANJUMP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GRANJUMP_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  set(GRANJUMP_SANITIZE ON CACHE BOOL "Build with AddressSanitizer and UndefinedBehaviorSanitizer" FORCE)
endif()

include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GSL REQUIRED)
find_package(NLopt REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# Warnings for our own targets only (never global flags).
add_library(granjump_warnings INTERFACE)
target_compile_options(granjump_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(GRANJUMP_SANITIZE)
  # -fno-sanitize-recover: a UBSan report aborts (fails the test) instead of printing and going on.
  target_compile_options(granjump_warnings INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all
                         -fno-omit-frame-pointer)
  target_link_options(granjump_warnings INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all)
  if(GRANJUMP_FUZZ)
    # Coverage instrumentation for libFuzzer in everything we compile; the fuzz targets add the driver.
    target_compile_options(granjump_warnings INTERFACE -fsanitize=fuzzer-no-link)
  endif()
endif()

add_subdirectory(lib)
add_subdirectory(app)

if(GRANJUMP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Installation: library, headers, CMake package config.
include(CMakePackageConfigHelpers)
install(TARGETS granjump granjump_warnings EXPORT granjumpTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS granjump_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY lib/include/granjump DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/granjump)
install(EXPORT granjumpTargets NAMESPACE granjump:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granjump)
configure_package_config_file(cmake/granjumpConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/granjumpConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granjump)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/granjumpConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/granjumpConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/granjumpConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granjump)
