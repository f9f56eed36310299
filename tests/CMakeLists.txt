# Test suite: unit tests per module (tests/unit), CLI end-to-end (tests/cli),
# install/find_package (tests/install), benchmarks (tests/bench, not run by ctest).
find_package(GTest REQUIRED)
include(GoogleTest)

# granjump_unit_test(<name> <source>...): one GoogleTest executable, tests discovered by ctest.
function(granjump_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE granjump::granjump granjump_warnings GTest::gtest_main GSL::gsl
    tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE GRANJUMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
endfunction()

add_subdirectory(unit)
add_subdirectory(cli)
add_subdirectory(install)
add_subdirectory(peers)     # issue 7: LAMMPS equivalence under MPI
add_subdirectory(stress)    # issue 8: edge-of-physics stress, interrupted writes, bad input
add_subdirectory(property)  # issue 8: monotonicity and scale invariance
if(GRANJUMP_FUZZ)
  add_subdirectory(fuzz)    # issue 8: libFuzzer targets (clang, sanitizers)
endif()
if(GRANJUMP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
