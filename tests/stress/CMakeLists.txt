# Stress tests (issue 8): the analytic chain at the edges of physics against 160-bit MPFR references,
# output files under interruption, and the bad-input contract of the command line.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MPFR REQUIRED IMPORTED_TARGET mpfr)

granjump_unit_test(stress_test froude_stress_test.cpp balance_stress_test.cpp atomic_file_stress_test.cpp
  dem_guard_stress_test.cpp interrupt_test.cpp)
target_link_libraries(stress_test PRIVATE PkgConfig::MPFR)

# The bad-input contract (issue 8, item 4; the table in manuals/user-guide.md, "Errors and exit
# codes"): each row is one test; expect_error.sh requires the exit code, an empty stdout and exactly
# one line on stderr matching the pattern (file/key/flag, value, what was expected).
# granjump_error_test(<name> <exit code> <regex> <args>...)
set(GJ_BAD ${CMAKE_CURRENT_SOURCE_DIR}/bad-input)
set(GJ_EX ${PROJECT_SOURCE_DIR}/examples/catching-dam.toml)
function(granjump_error_test name rc regex)
  add_test(NAME badinput.${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/expect_error.sh ${rc} ${regex} $<TARGET_FILE:granjump_cli> ${ARGN})
  set_tests_properties(badinput.${name} PROPERTIES ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
endfunction()
# Usage (exit 2)
granjump_error_test(no_subcommand 2 "A subcommand is required")
granjump_error_test(unknown_flag 2 "The following arguments were not expected: 3 --speed" size --case ${GJ_EX} --speed 3)
granjump_error_test(flag_not_a_number 2 "--u = abc: expected a number" size --case ${GJ_EX} --u abc)
granjump_error_test(bad_format 2 "--format: abc not in .text,brief,json." size --case ${GJ_EX} --format abc)
# Flag values out of range (exit 2): key, flag, value, unit, expected range
granjump_error_test(flag_negative 2 "h \\(--h\\) = -1 m: out of range, expected h > 0 m" size --case ${GJ_EX} --h -1)
granjump_error_test(flag_nan 2 "phi \\(--phi\\) = nan -: out of range, expected 0 < phi < 1" size --case ${GJ_EX} --phi nan)
granjump_error_test(flag_inf 2 "u \\(--u\\) = inf m/s: out of range, expected u > 0" size --case ${GJ_EX} --u inf)
granjump_error_test(slope_90 2 "slope_deg \\(--slope-deg\\) = 90 deg: out of range, expected 0 < slope_deg < 90"
  size --case ${GJ_EX} --slope-deg 90)
granjump_error_test(slope_0 2 "slope_deg \\(--slope-deg\\) = 0 deg: out of range" size --case ${GJ_EX} --slope-deg 0)
granjump_error_test(runup_below_1 2 "runup_lambda \\(--runup-lambda\\) = 0.5 -: out of range, expected runup_lambda >= 1"
  size --case ${GJ_EX} --runup-lambda 0.5)
granjump_error_test(phi_down_below_phi 2 "phi_down \\(--phi-down\\) = 0.3 -: out of range, expected phi <= phi_down < 1"
  size --case ${GJ_EX} --phi-down 0.3)
granjump_error_test(bad_dim 2 "dim \\(--dim\\) = '4d': expected '2d' or '3d'" size --case ${GJ_EX} --dim 4d)
granjump_error_test(missing_field 2 "missing input 'u' \\[m/s\\].*--u" size --h 1 --phi 0.5 --slope-deg 30 --d 0.04 --mu-b 0.3)
granjump_error_test(missing_friction 2 "missing input 'mu_b'" size --h 1 --u 5 --phi 0.5 --slope-deg 30 --d 0.04)
# Case files (exit 2): the file, the key, the value
granjump_error_test(case_missing 2 "--case: no such file '.*does-not-exist.toml'" size --case ${GJ_BAD}/does-not-exist.toml)
granjump_error_test(case_out_of_range 2 "phi \\(.*phi-out-of-range.toml\\) = 1.5 -: out of range, expected 0 < phi < 1"
  size --case ${GJ_BAD}/phi-out-of-range.toml)
granjump_error_test(case_unknown_key 2 "unknown-key.toml: unknown key 'speed'. known keys: dim, coefficients, closure, h, u"
  size --case ${GJ_BAD}/unknown-key.toml)
granjump_error_test(case_wrong_type 2 "wrong-type.toml: key 'h' must be a number \\(m\\), got a string"
  size --case ${GJ_BAD}/wrong-type.toml)
granjump_error_test(case_syntax 2 "syntax-error.toml:4:5: not valid TOML" size --case ${GJ_BAD}/syntax-error.toml)
granjump_error_test(case_newline_in_key 2 "unknown key 'u\\\\nspeed'" size --case ${GJ_BAD}/newline-in-key.toml)
granjump_error_test(case_grain_thicker 2 "d \\(.*\\) = 0.04 m: out of range, expected 0 < d < h"
  size --case ${GJ_BAD}/grain-thicker-than-flow.toml)
granjump_error_test(case_phi_above_packing 2 "phi \\(.*\\) = 0.7: exceeds the default phi_down = 0.64"
  size --case ${GJ_BAD}/phi-above-packing.toml)
granjump_error_test(case_overflow 2 "h = 1e\\+300 m: the intermediate h2 \\[m\\] exceeds 1e\\+300, not representable in double precision"
  size --case ${GJ_BAD}/overflow.toml)
# Overflow is an input error naming the input, never "no jump" or a NaN (issue 19, item 12).
granjump_error_test(overflow_u_froude 2 "u = 1e\\+155 m/s: the intermediate Fr\\^2 = u\\^2/\\(g h cos zeta\\) exceeds"
  size --case ${GJ_EX} --u 1e155)
granjump_error_test(overflow_u_cubic 2 "u = 1e\\+150 m/s: the intermediate the balance cubic"
  size --case ${GJ_EX} --u 1e150)
granjump_error_test(overflow_rho_load 2 "rho_p = 1e\\+299 kg/m\\^3: the intermediate .*load"
  size --case ${GJ_EX} --rho-p 1e299)
# Coefficient sets and files (exit 2)
granjump_error_test(coef_unknown_set 2 "--coefficients 'nope': no such coefficient set" size --case ${GJ_EX} --coefficients nope)
granjump_error_test(coef_gamma_mismatch 2 "coefficients-gamma-mismatch.toml: gamma = 7 but alpha\\*beta = 6"
  size --case ${GJ_EX} --coefficients ${GJ_BAD}/coefficients-gamma-mismatch.toml)
granjump_error_test(coef_negative 2 "coefficients-negative.toml: key 'alpha' must be a positive finite number"
  size --case ${GJ_EX} --coefficients ${GJ_BAD}/coefficients-negative.toml)
granjump_error_test(coef_closure_negative 2 "coefficients-closure-negative.toml: \\[closure.factors.k_out\\] falls to k_out = -0.[0-9]+ inside froude_range"
  size --dim 2d --h 0.2 --u 3 --phi 0.5 --slope-deg 24 --d 0.04 --mu-b 0.24 --coefficients ${GJ_BAD}/coefficients-closure-negative.toml)
granjump_error_test(coef_syntax 2 "coefficients-syntax.toml:2:" size --case ${GJ_EX} --coefficients ${GJ_BAD}/coefficients-syntax.toml)
granjump_error_test(coef_wrong_dim 2 "key 'dim' is '2d', but a 3d set was asked for"
  size --case ${GJ_EX} --coefficients ${PROJECT_SOURCE_DIR}/data/coefficients/provisional-2d.toml)
# No physical solution (exit 3) only when --require-jump demands a jump; without it `size` sizes the
# dam without the jump criterion (exit 0, tests/cli).
granjump_error_test(subcritical 3 "no standing jump: incoming flow is subcritical, F = 0.466878 <= 1"
  size --case ${GJ_EX} --u 1 --require-jump)
granjump_error_test(critical 3 "no standing jump: incoming flow is subcritical, F = 0.980444"
  size --case ${GJ_EX} --u 2.1 --require-jump)
granjump_error_test(no_balance_root 3 "no standing jump balances: .*none has H = h2/h1 > 1"
  size --case ${GJ_BAD}/no-balance-root.toml --require-jump)

# The existence map of manuals/theory.md ("Where the physical root stops existing"): a program that
# prints figures, not a test.
add_executable(stress_existence_boundary existence_boundary.cpp)
target_link_libraries(stress_existence_boundary PRIVATE granjump::granjump granjump_warnings)

# The sanitizer/fuzz job needs clang with its sanitizer and libFuzzer runtimes: without them the
# normal suite fails here (rather than the job being skipped).
find_program(GRANJUMP_CLANGXX NAMES clang++ clang++-14)
add_test(NAME toolchain.clang_sanitizers_and_libfuzzer
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_sanitizers.sh "${GRANJUMP_CLANGXX}")

# Nothing lost for `granjump sweep --out` (issue 8, item 5): runs killed by SIGINT/SIGTERM/SIGKILL at
# spread-out moments leave nothing or the complete CSV.
add_test(NAME stress.sweep_interrupted
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/interrupt_sweep.sh $<TARGET_FILE:granjump_cli>
          ${PROJECT_SOURCE_DIR}/examples/sweep-catching-dam.toml)
set_tests_properties(stress.sweep_interrupted PROPERTIES ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")

# A DEM run asked for 2 threads on a team of fewer (OMP_THREAD_LIMIT=1, OMP_DYNAMIC): the same run to the last
# digit (issue 19, item 1).
add_test(NAME stress.dem_thread_team_smaller_than_asked
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dem_thread_team.sh $<TARGET_FILE:granjump_cli>
          ${PROJECT_SOURCE_DIR}/tests/peers/small-chute-2d.toml)

# The kill tests below check behaviour, not memory, and cost 15-25 s CPU each in Release: the sanitizer
# build (GRANJUMP_SANITIZE, several times slower DEM) leaves them to the normal build.
if(NOT GRANJUMP_SANITIZE)
# Nothing lost for `granjump validate` (issue 8, item 5): runs of a tiny 3-case index (interrupt/index.toml)
# killed by SIGTERM / SIGINT at five moments leave only complete files, exit 128 + signal with one line, and
# resume to the same results table (bit-identical rows but wall_time_s) without re-running finished cases.
# (SIGINT: three of the five moments.)
foreach(sig TERM INT)
  set(variant "")
  if(sig STREQUAL "INT")
    set(variant short)
  endif()
  add_test(NAME stress.validate_killed_sig${sig}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/interrupt_validate.sh $<TARGET_FILE:granjump_cli>
            ${CMAKE_CURRENT_SOURCE_DIR}/interrupt/index.toml ${sig} ${variant})
  set_tests_properties(stress.validate_killed_sig${sig} PROPERTIES LABELS "stress;interrupt"
    ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
endforeach()
# `granjump validate` resumes a case only in the thread class it was run in, 1 or 2+ (issue 19, item 4); the
# committed calibration directory (1 thread) still resumes every case.
add_test(NAME stress.validate_resume_thread_class
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/validate_thread_class.sh $<TARGET_FILE:granjump_cli>
          ${CMAKE_CURRENT_SOURCE_DIR}/interrupt/index.toml ${PROJECT_SOURCE_DIR}/data/validation/results/calibration)
set_tests_properties(stress.validate_resume_thread_class PROPERTIES
  ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
# Interrupted snapshot writes of `granjump simulate` (SIGTERM, SIGKILL): complete snapshot files, no manifest,
# and `granjump measure` refuses the directory.
add_test(NAME stress.snapshots_killed
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/interrupt_snapshots.sh $<TARGET_FILE:granjump_cli>
          ${CMAKE_CURRENT_SOURCE_DIR}/interrupt/snapshot-scene.toml)
set_tests_properties(stress.snapshots_killed PROPERTIES LABELS "stress;interrupt"
  ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
endif()

# Trust audit (issue 19, items 10-20; issue 18, item 3): the bad-input contract across every subcommand.
set(GJ_SWEEP --spec ${PROJECT_SOURCE_DIR}/examples/sweep-catching-dam.toml)
set(GJ_CHUTE ${PROJECT_SOURCE_DIR}/examples/scenes/uniform-chute-2d.toml)
set(GJ_JUMP ${PROJECT_SOURCE_DIR}/examples/scenes/jump-2d-h10.toml)
set(GJ_TABLE ${PROJECT_SOURCE_DIR}/tests/cli/validation/synthetic-2d.csv)
set(GJ_NODIR ${CMAKE_CURRENT_BINARY_DIR}/no-such-directory)
# Item 10: every count, size and seed flag has a range (manuals/user-guide.md, "Flag ranges"); exit 2 naming it
set(GJ_INT "out of range, expected an integer from")
granjump_error_test(sweep_threads_huge 2 "--threads: 100000: ${GJ_INT} 0 to 256" sweep ${GJ_SWEEP} --threads 100000)
granjump_error_test(sweep_samples_negative 2 "--samples: -5: ${GJ_INT} 2 to 10000000" sweep ${GJ_SWEEP} --samples -5)
granjump_error_test(sweep_samples_huge 2 "--samples: 1e12: ${GJ_INT} 2 to 10000000" sweep ${GJ_SWEEP} --samples 1e12)
granjump_error_test(sweep_samples_fraction 2 "--samples: 2.5 is not an integer" sweep ${GJ_SWEEP} --samples 2.5)
granjump_error_test(sweep_seed_negative 2 "--seed: -1: ${GJ_INT} 0 to 18446744073709551615" sweep ${GJ_SWEEP} --seed -1)
granjump_error_test(sweep_seed_overflow 2 "--seed: 99999999999999999999999: ${GJ_INT} 0 to"
  sweep ${GJ_SWEEP} --seed 99999999999999999999999)
granjump_error_test(sweep_replicates_huge 2 "--replicates: 5000: ${GJ_INT} 0 to 1000" sweep ${GJ_SWEEP} --replicates 5000)
granjump_error_test(sweep_bootstrap_negative 2 "--bootstrap: -1: ${GJ_INT} 10 to 100000"
  sweep ${GJ_SWEEP} --sensitivity --bootstrap -1)
granjump_error_test(calibrate_seed_negative 2 "--seed: -1: ${GJ_INT} 0 to" calibrate --data ${GJ_TABLE} --dim 2d --seed -1)
granjump_error_test(calibrate_bootstrap_negative 2 "--bootstrap: -5: ${GJ_INT} 0 to 1000000"
  calibrate --data ${GJ_TABLE} --dim 2d --bootstrap -5)
granjump_error_test(simulate_steps_negative 2 "--steps: -1: ${GJ_INT} 0 to 1000000000" simulate --scene ${GJ_CHUTE} --steps -1)
granjump_error_test(simulate_threads_huge 2 "--threads: 100000: ${GJ_INT} 1 to 256" simulate --scene ${GJ_CHUTE} --threads 100000)
granjump_error_test(validate_threads_zero 2 "--threads: 0: ${GJ_INT} 1 to 256" validate --all --threads 0)
granjump_error_test(export_snapshots_negative 2 "--snapshots: -3: ${GJ_INT} 0 to 100000"
  export --scene ${GJ_JUMP} --gate-opening 0.2 --snapshots -3 --out ${CMAKE_CURRENT_BINARY_DIR}/export-x-snapshots-negative)
# Item 11: the flag given is the flag named
granjump_error_test(sensitivity_samples_zero 2 "^granjump: --sensitivity-samples: 0: ${GJ_INT} 2 to 1000000"
  sweep ${GJ_SWEEP} --sensitivity --sensitivity-samples 0)
# Item 13: a directory where a file is expected (unreadable files: unreadable_input.sh below)
granjump_error_test(case_is_directory 2 "--case: '.*bad-input' is a directory, expected a file" size --case ${GJ_BAD})
granjump_error_test(scene_is_directory 2 "--scene: '.*bad-input' is a directory, expected a file" simulate --scene ${GJ_BAD})
granjump_error_test(spec_is_directory 2 "--spec: '.*bad-input' is a directory" sweep --spec ${GJ_BAD})
granjump_error_test(table_is_directory 2 "--table: '.*bad-input' is a directory" validate --table ${GJ_BAD})
granjump_error_test(data_is_directory 2 "--data: '.*bad-input' is a directory" calibrate --data ${GJ_BAD} --dim 2d)
granjump_error_test(index_is_directory 2 "--index: '.*bad-input' is a directory" validate --all --index ${GJ_BAD})
granjump_error_test(coefficients_is_directory 2 "--coefficients: '.*bad-input/' is a directory"
  size --case ${GJ_EX} --coefficients ${GJ_BAD}/)
granjump_error_test(gate_schedule_is_directory 2 "--gate-schedule: '.*bad-input' is a directory"
  export --scene ${GJ_JUMP} --gate-schedule ${GJ_BAD} --out ${CMAKE_CURRENT_BINARY_DIR}/export-x-gate-schedule-is-directory)
granjump_error_test(snapshots_is_file 2 "--snapshots .*catching-dam.toml: is a file, expected a snapshot directory"
  measure --snapshots ${GJ_EX})
add_test(NAME stress.unreadable_input COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/unreadable_input.sh $<TARGET_FILE:granjump_cli>)
# Item 14: options the run would ignore are refused (or honoured: simulate_snapshots_flag.sh below)
granjump_error_test(simulate_snapshots_periodic 2 "--snapshots: .* is a periodic_chute scene, which writes no snapshots"
  simulate --scene ${GJ_CHUTE} --snapshots ${CMAKE_CURRENT_BINARY_DIR}/snaps-x)
granjump_error_test(simulate_flux_periodic 2 "--flux-csv: .* is a periodic_chute scene, which records no flux"
  simulate --scene ${GJ_CHUTE} --flux-csv ${CMAKE_CURRENT_BINARY_DIR}/flux-x.csv)
granjump_error_test(simulate_steps_standing_jump 2 "--steps 100: .* is a standing_jump scene, which runs until its steady-state test"
  simulate --scene ${GJ_JUMP} --steps 100)
granjump_error_test(validate_table_results 2 "--table excludes --results"
  validate --table ${GJ_TABLE} --results ${CMAKE_CURRENT_BINARY_DIR}/results-x)
granjump_error_test(validate_table_threads 2 "--table excludes --threads" validate --table ${GJ_TABLE} --threads 2)
granjump_error_test(measure_lammps_dt_nan 2 "--lammps-dt: nan: out of range, expected a finite number > 0"
  measure --lammps-dump ${PROJECT_SOURCE_DIR}/examples/snapshots/synthetic-jump-2d-lammps/dump.* --lammps-dt nan)
granjump_error_test(measure_lammps_option_for_csv 2 "--lammps-dt requires --lammps-dump"
  measure --snapshots ${PROJECT_SOURCE_DIR}/examples/snapshots/synthetic-jump-2d --lammps-dt 1e-5)
granjump_error_test(measure_json_profiles_text 2 "--json-profiles: applies with --format json only"
  measure --snapshots ${PROJECT_SOURCE_DIR}/examples/snapshots/synthetic-jump-2d --json-profiles)
granjump_error_test(sweep_sequence_mc 2 "--sequence: applies to --method qmc only" sweep ${GJ_SWEEP} --method mc --sequence halton)
granjump_error_test(sweep_bootstrap_no_sensitivity 2 "--bootstrap: applies with --sensitivity only" sweep ${GJ_SWEEP} --bootstrap 50)
add_test(NAME stress.simulate_snapshots_flag COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/simulate_snapshots_flag.sh
  $<TARGET_FILE:granjump_cli> ${CMAKE_CURRENT_SOURCE_DIR}/interrupt/scenes/tiny-z35-mb005.toml)
# Item 16: malformed LAMMPS dumps and empty snapshots name the file and the cause
granjump_error_test(lammps_atoms_huge 2 "lammps-atoms-1e18.dump line 4: ITEM: NUMBER OF ATOMS = '1e18': expected an integer from 0 to 100000000"
  measure --lammps-dump ${GJ_BAD}/lammps-atoms-1e18.dump --slope-deg 24 --d 0.04)
granjump_error_test(lammps_atoms_negative 2 "lammps-atoms-negative.dump line 4: ITEM: NUMBER OF ATOMS = '-1': expected an integer"
  measure --lammps-dump ${GJ_BAD}/lammps-atoms-negative.dump --slope-deg 24 --d 0.04)
granjump_error_test(snapshot_header_only 2 "snapshot .*snapshots-header-only/snap_a.csv: no grains \\(a header and no rows\\)"
  measure --snapshots ${GJ_BAD}/snapshots-header-only --slope-deg 24 --d 0.04)
# Item 17: another engine's snap_NNNN.csv beside a flux table; granjump's own run marker
add_test(NAME stress.measure_foreign_snapshots COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/measure_foreign_snapshots.sh
  $<TARGET_FILE:granjump_cli> ${PROJECT_SOURCE_DIR}/examples/snapshots/synthetic-jump-2d)
# Item 18: output paths are checked before the work: no DEM run, no sweep, no report printed first
granjump_error_test(simulate_flux_csv_no_dir 2 "--flux-csv '.*no-such-directory/f.csv': the directory '.*no-such-directory' does not exist"
  simulate --scene ${GJ_JUMP} --flux-csv ${GJ_NODIR}/f.csv)
set_tests_properties(badinput.simulate_flux_csv_no_dir PROPERTIES TIMEOUT 30)  # the DEM run alone takes minutes
granjump_error_test(sweep_out_no_dir 2 "--out '.*no-such-directory/s.csv': the directory .* does not exist"
  sweep ${GJ_SWEEP} --samples 1000000 --out ${GJ_NODIR}/s.csv)
set_tests_properties(badinput.sweep_out_no_dir PROPERTIES TIMEOUT 30)
granjump_error_test(sweep_out_is_directory 2 "--out '.*bad-input': is a directory, expected a file name" sweep ${GJ_SWEEP} --out ${GJ_BAD})
granjump_error_test(calibrate_out_no_dir 2 "--out '.*no-such-directory/set.toml': the directory"
  calibrate --data ${GJ_TABLE} --dim 2d --bootstrap 0 --out ${GJ_NODIR}/set.toml)
granjump_error_test(validate_plot_is_file 2 "--plot '.*synthetic-2d.csv': exists and is not a directory"
  validate --table ${GJ_TABLE} --plot ${GJ_TABLE})
granjump_error_test(measure_plot_is_file 2 "--plot '.*catching-dam.toml': exists and is not a directory"
  measure --snapshots ${PROJECT_SOURCE_DIR}/examples/snapshots/synthetic-jump-2d --plot ${GJ_EX})
granjump_error_test(export_out_is_file 2 "--out '.*catching-dam.toml': exists and is not a directory"
  export --scene ${GJ_CHUTE} --out ${GJ_EX})
# Item 19: SIGINT stops simulate at a safe point and says what was kept and how to re-run
add_test(NAME stress.simulate_interrupted COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/simulate_interrupted.sh
  $<TARGET_FILE:granjump_cli> ${GJ_CHUTE} ${CMAKE_CURRENT_SOURCE_DIR}/interrupt/snapshot-scene.toml)
# Item 20: a second process writing the same output is refused at its start
add_test(NAME stress.concurrent_out COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/concurrent_out.sh
  $<TARGET_FILE:granjump_cli> ${PROJECT_SOURCE_DIR}/examples/sweep-catching-dam.toml ${GJ_TABLE})
set_tests_properties(stress.unreadable_input stress.simulate_snapshots_flag stress.measure_foreign_snapshots
  stress.simulate_interrupted stress.concurrent_out PROPERTIES ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
# Issue 18, item 3: enums in any case, a mistyped flag gets the nearest one, a unit suffix is refused
granjump_error_test(flag_typo_size 2 "not expected: 30 --slope. did you mean --slope-deg \\(for --slope\\)\\?"
  size --case ${GJ_EX} --slope 30)
granjump_error_test(flag_typo_sweep 2 "did you mean --samples \\(for --sample\\)" sweep ${GJ_SWEEP} --sample 100)
granjump_error_test(flag_typo_measure 2 "did you mean --lammps-dump \\(for --lammps-dumps\\)" measure --lammps-dumps x)
granjump_error_test(unit_suffix_h 2 "--h: '2m' has a unit \\('m'\\). the unit is implied \\(m\\): give --h 2"
  size --case ${GJ_EX} --h 2m)
granjump_error_test(unit_suffix_u 2 "--u: '5m/s' has a unit \\('m/s'\\). the unit is implied \\(m/s\\): give --u 5"
  size --case ${GJ_EX} --u 5m/s)
granjump_error_test(unit_suffix_dam_height 2 "--dam-height: '9 m' has a unit \\('m'\\). the unit is implied \\(m\\)"
  sweep ${GJ_SWEEP} --dam-height "9 m")
granjump_error_test(unit_suffix_slope 2 "--slope-deg: '24deg' has a unit \\('deg'\\). the unit is implied \\(deg\\)"
  measure --snapshots ${PROJECT_SOURCE_DIR}/examples/snapshots/synthetic-jump-2d --slope-deg 24deg)
granjump_error_test(unit_suffix_count 2 "--samples: '100k' has a suffix \\('k'\\). --samples takes a plain number"
  sweep ${GJ_SWEEP} --samples 100k)
granjump_error_test(enum_bad_value 2 "--format: XML not in \\{text,brief,json\\}" size --case ${GJ_EX} --format XML)
granjump_error_test(subcommand_typo 2 "A subcommand is required. did you mean sweep \\(for sweeep\\)" sweeep --spec x)
granjump_error_test(export_inflow_scene 2 "has an \\[inflow\\] boundary, which the LAMMPS deck does not have"
  export --scene ${PROJECT_SOURCE_DIR}/examples/scenes/inflow-2d.toml --out ${CMAKE_CURRENT_BINARY_DIR}/export-inflow)
granjump_error_test(validate_design_no_mu_b 2 "validate --design needs mu_b"
  validate --design ${CMAKE_CURRENT_SOURCE_DIR}/bad-input/design-no-mu-b.toml --results ${CMAKE_CURRENT_BINARY_DIR}/design-x)
granjump_error_test(validate_design_seeds 2 "--seeds: 0: out of range, expected an integer from 1 to 64"
  validate --design ${PROJECT_SOURCE_DIR}/examples/design-check-2d.toml --seeds 0 --results ${CMAKE_CURRENT_BINARY_DIR}/design-y)
granjump_error_test(validate_dim_needs_design 2 "--dim requires --design"
  validate --dim 2d --all)
granjump_error_test(validate_design_subcritical 2 "no standing jump to re-simulate"
  validate --design ${CMAKE_CURRENT_SOURCE_DIR}/bad-input/design-subcritical.toml --results ${CMAKE_CURRENT_BINARY_DIR}/design-z)
granjump_error_test(export_snapshots_periodic 2 "scene.kind 'periodic_chute': --snapshots belongs to standing_jump scenes"
  export --scene ${GJ_CHUTE} --snapshots 5 --out ${CMAKE_CURRENT_BINARY_DIR}/export-y)
