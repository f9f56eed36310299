# Stress tests (issue 8): the analytic chain at the edges of physics against 256-bit MPFR references,
# output files under interruption, and the bad-input contract of the command line.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MPFR REQUIRED IMPORTED_TARGET mpfr)

granjump_unit_test(stress_test froude_stress_test.cpp balance_stress_test.cpp)
target_link_libraries(stress_test PRIVATE PkgConfig::MPFR)
