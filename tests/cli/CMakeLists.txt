# End-to-end tests of the granjump command: exit codes and the lines a user reads.
set(GJ $<TARGET_FILE:granjump_cli>)
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
set(EX ${PROJECT_SOURCE_DIR}/examples)

# granjump_cli_test(<name> <exit code> <regex> <args>...)
function(granjump_cli_test name rc regex)
  add_test(NAME cli.${name} COMMAND ${EXPECT} ${rc} ${regex} ${GJ} ${ARGN})
  set_tests_properties(cli.${name} PROPERTIES ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
endfunction()

set(REF3 --coefficients ${CMAKE_CURRENT_SOURCE_DIR}/reference-3d.toml)
granjump_cli_test(size_demo 0 "required dam height +[0-9.]+ m" size --case ${EX}/catching-dam.toml)
granjump_cli_test(size_text 0 "required dam height +7\\.71 m" size --case ${EX}/catching-dam.toml ${REF3})
granjump_cli_test(size_brief 0 "^required dam height 7\\.710 m" size --case ${EX}/catching-dam.toml --format brief ${REF3})
granjump_cli_test(size_json_keys 0 "\"required_height_m\": 7\\.71"
  size --case ${EX}/catching-dam.toml --format json ${REF3})
granjump_cli_test(size_json_default_calibrated 0 "\"status\": \"calibrated\""
  size --case ${EX}/catching-dam.toml --format json)
# The closure (issue 16 item 3): dem's measured closure by default, named with its error; the paper's on request
# (6.231 m with the paper-fidelity dem-3d's L = 2.580 m; 6.176 m with the quick set's 2.51 m); mu_eff is then an
# input, and refused with the measured one.
granjump_cli_test(size_json_measured_closure 0 "\"name\": \"budget-dem-2d\""
  size --case ${EX}/catching-dam.toml --format json)
granjump_cli_test(size_closure_paper 0 "height behind the jump h2 +6\\.231 m"
  size --case ${EX}/catching-dam.toml --closure paper)
# ... and it says how the unused measured closure's error was measured (dem-3d's on the 6 paper-fidelity 3-D cases it
# was not fitted on: data/validation/results/paper-3d/README.md, 6.5 % / 14.2 %)
granjump_cli_test(size_closure_paper_names_error_method 0 "has h2 error median 6\\.5 %, p90 14\\.2 % \\(calibrated on 42 2d cases, applied to the 6 3d"
  size --case ${EX}/catching-dam.toml --closure paper --format brief)
granjump_cli_test(size_mu_eff_with_measured_closure 2 "mu_eff is an input of the paper's closure only"
  size --case ${EX}/catching-dam.toml --mu-eff 0.3)
granjump_cli_test(size_bad_closure 2 "closure \\(--closure\\) = 'budget': expected 'measured'"
  size --case ${EX}/catching-dam.toml --closure budget)
granjump_cli_test(size_flags_only 0 "height behind the jump h2 +0\\.9789 m"
  size --dim 2d --h 0.2 --u 3 --phi 0.5 --slope-deg 24 --d 0.04 --mu-b 0.24 --coefficients ${PROJECT_SOURCE_DIR}/tests/cli/reference-2d.toml)
granjump_cli_test(size_lab_chute_2d 0 "L/h = 15\\.998\\), height behind the jump h2 = 0\\.979 m"
  size --case ${EX}/lab-chute-2d.toml --format brief --coefficients ${CMAKE_CURRENT_SOURCE_DIR}/reference-2d.toml)
granjump_cli_test(size_guide_runup_governs 0 "governed by energy run-up"
  size --case ${EX}/catching-dam.toml --u 20 --runup-lambda 1 --format brief)
granjump_cli_test(size_flag_overrides_file 0 "thickness h +2 m" size --case ${EX}/catching-dam.toml --h 2)
# No standing jump is a result (issue 16, item 5): the dam sized without the jump criterion, exit 0;
# exit 3 only when --require-jump demands a jump.
granjump_cli_test(size_subcritical 0 "jump criterion absent: no standing jump: incoming flow is subcritical, F = 0\\.46"
  size --case ${EX}/catching-dam.toml --u 1 --format brief)
granjump_cli_test(size_subcritical_governs 0 "required dam height 2\\.200 m \\(governed by incoming flow depth h\\)"
  size --case ${EX}/catching-dam.toml --u 1 --format brief)
granjump_cli_test(size_subcritical_json_null 0 "^  \"jump\": null,$"
  size --case ${EX}/catching-dam.toml --u 1 --format json)
granjump_cli_test(size_subcritical_json_reason 0 "\"jump_absent_reason\": \"no standing jump: incoming flow is subcritical"
  size --case ${EX}/catching-dam.toml --u 1 --format json)
granjump_cli_test(size_require_jump 3 "no standing jump: incoming flow is subcritical, F = 0\\.46"
  size --case ${EX}/catching-dam.toml --u 1 --require-jump)
granjump_cli_test(size_require_jump_with_jump 0 "required dam height 7\\.660 m"
  size --case ${EX}/catching-dam.toml --require-jump --format brief)
granjump_cli_test(size_negative_h 2 "h \\(--h\\) = -1 m: out of range, expected h > 0 m"
  size --case ${EX}/catching-dam.toml --h -1)
granjump_cli_test(size_nan 2 "phi \\(--phi\\) = nan" size --case ${EX}/catching-dam.toml --phi nan)
granjump_cli_test(size_unparsable 2 "Could not convert: --u = abc: expected a number"
  size --case ${EX}/catching-dam.toml --u abc)
granjump_cli_test(size_missing_case 2 "no such file" size --case ${EX}/does-not-exist.toml)
granjump_cli_test(size_missing_field 2 "missing input 'u'" size --h 1 --phi 0.5 --slope-deg 30 --d 0.04 --mu-b 0.3)
granjump_cli_test(size_bad_dim 2 "dim \\(--dim\\) = '4d'" size --case ${EX}/catching-dam.toml --dim 4d)
granjump_cli_test(size_unknown_set 2 "no such coefficient set" size --case ${EX}/catching-dam.toml --coefficients nope)
granjump_cli_test(size_no_subcommand 2 "subcommand" )
# granjump sweep (examples/sweep-catching-dam.toml; malformed specs in tests/unit/uncertainty/data).
set(SWEEP --spec ${EX}/sweep-catching-dam.toml --samples 20000)
set(SWEEP_BAD ${PROJECT_SOURCE_DIR}/tests/unit/uncertainty/data)
granjump_cli_test(sweep_quantiles 0 "95 % quantile +[0-9.]+ m +CI [0-9.]+ to [0-9.]+ m" sweep ${SWEEP})
granjump_cli_test(sweep_overflow 0 "overflow probability of a 9 m dam: P\\(required height > 9 m\\) = 0\\.[0-9]+ \\(CI"
  sweep ${SWEEP})
granjump_cli_test(sweep_sensitivity 0 "u +[01]\\.[0-9]+ \\[ *[01]\\.[0-9]+, +[01]\\.[0-9]+\\]" sweep ${SWEEP} --sensitivity
  --sensitivity-samples 2048)
granjump_cli_test(sweep_json 0 "\"required_height_m\": \\{" sweep ${SWEEP} --method lhs --format json)
granjump_cli_test(sweep_csv 0 "required_height_m,quantile,0\\.95," sweep ${SWEEP} --method mc --format csv)
granjump_cli_test(sweep_out 0 "per-sample table: .*sweep-samples\\.csv \\(20000 rows\\)" sweep ${SWEEP}
  --out ${CMAKE_CURRENT_BINARY_DIR}/sweep-samples.csv)
granjump_cli_test(sweep_plot 0 "figure: .*required-height-exceedance\\.png" sweep ${SWEEP}
  --plot ${CMAKE_CURRENT_BINARY_DIR}/sweep-plot)
# The histogram labels the tails beyond its bars instead of piling them into the end bars (issue 18, item 6).
add_test(NAME cli.sweep_histogram_tails COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_histogram_tails.sh ${GJ}
  ${EX}/sweep-catching-dam.toml ${CMAKE_CURRENT_BINARY_DIR}/sweep-histogram-tails)
granjump_cli_test(sweep_bad_dist 2 "key 'h': dist = 'gauss': expected normal" sweep --spec ${SWEEP_BAD}/sweep-bad-dist.toml)
granjump_cli_test(sweep_no_jump 0 "P\\(no standing jump\\) = 1 \\(CI 0\\.99[0-9]* to 1\\)"
  sweep --spec ${SWEEP_BAD}/sweep-no-jump.toml --samples 1000)
granjump_cli_test(sweep_bad_method 2 "--method" sweep ${SWEEP} --method grid)
granjump_cli_test(sweep_bad_quantile 2 "--quantiles: 1\\.5 is not a probability" sweep ${SWEEP} --quantiles 0.5,1.5)
granjump_cli_test(sweep_missing_spec 2 "--spec: no such file" sweep --spec ${EX}/does-not-exist.toml)
# granjump measure on the committed synthetic jump (examples/snapshots/make_synthetic_jump.py).
set(SNAP ${EX}/snapshots/synthetic-jump-2d)
granjump_cli_test(measure_text 0 "length L +1\\.2288 m" measure --snapshots ${SNAP})
granjump_cli_test(measure_json 0 "\"length_m\": 1\\.228" measure --snapshots ${SNAP} --format json)
granjump_cli_test(measure_lammps_gz 0 "length L +1\\.2288 m" measure --lammps-dump ${SNAP}-lammps/dump.*
  --slope-deg 24 --d 0.04 --ignore-x-below 0.5)
granjump_cli_test(measure_plot 0 "plot: .*jump_profiles\\.png" measure --snapshots ${SNAP}
  --plot ${CMAKE_CURRENT_BINARY_DIR}/measure-plot)
granjump_cli_test(measure_no_source 2 "give --snapshots DIR or --lammps-dump" measure)
granjump_cli_test(measure_missing_dir 2 "no such directory" measure --snapshots ${EX}/does-not-exist)
granjump_cli_test(measure_bad_cutoff 2 "cutoff \\(--cutoff\\) = 1\\.5: out of range" measure --snapshots ${SNAP} --cutoff 1.5)
granjump_cli_test(measure_no_jump 3 "no jump in \\[0\\.5, 1\\.2\\] m" measure --snapshots ${SNAP} --x-max 1.2)
# the momentum budget (issue 16 item 2): the committed snapshots carry no contact side files
granjump_cli_test(measure_budget_no_contacts 0 "contact terms unavailable: no contact side file" measure --snapshots ${SNAP}
  --budget)
granjump_cli_test(measure_budget_json_null 0 "\"residual\": null" measure --snapshots ${SNAP} --budget --format json)
granjump_cli_test(measure_budget_no_jump 0 "no jump .*the momentum budget alone" measure --snapshots ${SNAP} --x-max 1.2
  --budget-between 0.6 1.1)
granjump_cli_test(measure_budget_bad_range 2 "x = 3 and 1 m: expected finite x1 < x2 \\(--budget-between\\)"
  measure --snapshots ${SNAP} --budget-between 3 1)
granjump_cli_test(measure_lammps_no_match 2 "no file matches" measure --lammps-dump ${EX}/does-not-exist/dump.*)
# Relative input paths resolve the same way in every subcommand: the current directory first, then the source
# tree (granjump/platform/input_path.h). These run in the build tree, outside the repository, with no data override.
set(ELSEWHERE ${CMAKE_CURRENT_BINARY_DIR}/elsewhere)
file(MAKE_DIRECTORY ${ELSEWHERE}/cwd-first/examples)
file(READ ${EX}/catching-dam.toml CATCHING_DAM)
string(REPLACE "h = 1.2 " "h = 2.0 " CATCHING_DAM_H2 "${CATCHING_DAM}")
file(WRITE ${ELSEWHERE}/cwd-first/examples/catching-dam.toml "${CATCHING_DAM_H2}")
function(granjump_cli_test_in dir name rc regex)
  add_test(NAME cli.${name} COMMAND ${EXPECT} ${rc} ${regex} ${GJ} ${ARGN} WORKING_DIRECTORY ${dir})
endfunction()
granjump_cli_test_in(${ELSEWHERE} paths_measure_snapshots 0 "length L +1\\.2288 m"
  measure --snapshots examples/snapshots/synthetic-jump-2d)
granjump_cli_test_in(${ELSEWHERE} paths_measure_lammps_glob 0 "length L +1\\.2288 m"
  measure --lammps-dump examples/snapshots/synthetic-jump-2d-lammps/dump.* --slope-deg 24 --d 0.04 --ignore-x-below 0.5)
granjump_cli_test_in(${ELSEWHERE} paths_size_case 0 "thickness h +1\\.2 m" size --case examples/catching-dam.toml)
granjump_cli_test_in(${ELSEWHERE} paths_size_coefficient_file 0 "required dam height 7\\.710 m"
  size --case examples/catching-dam.toml --coefficients tests/cli/reference-3d.toml --format brief)
granjump_cli_test_in(${ELSEWHERE} paths_sweep_spec 0 "samples: 1000 with a design value"
  sweep --spec examples/sweep-catching-dam.toml --samples 1000)
granjump_cli_test_in(${ELSEWHERE} paths_simulate_scene 0 "wrote 2000 initial grains"
  simulate --scene examples/scenes/uniform-chute-2d.toml --write-initial init.csv --steps 0)
granjump_cli_test_in(${ELSEWHERE} paths_validate_table 0 "PASS +3-D L/h spans about 6-15"
  validate --table tests/cli/validation/facts-3d-in-range.csv)
granjump_cli_test_in(${ELSEWHERE} paths_calibrate_data 0 "coefficient set \\(2d\\)"
  calibrate --data tests/cli/validation/synthetic-2d.csv --dim 2d --bootstrap 0)
granjump_cli_test_in(${ELSEWHERE} paths_export_cases 2 "--case 'no-such-case': not a case of"
  export --cases data/validation/index.toml --case no-such-case --gate-opening 0.2 --out export-x)
granjump_cli_test_in(${ELSEWHERE}/cwd-first paths_current_directory_first 0 "thickness h +2 m"
  size --case examples/catching-dam.toml)
granjump_cli_test_in(${ELSEWHERE} paths_missing_names_what_was_typed 2 "--case: no such file 'examples/nope\\.toml'"
  size --case examples/nope.toml)
# granjump export (issue 7)
granjump_cli_test(export_lammps 0 "grains 2000, atom types 1, largest k_n binning error 0\\.00 %"
  export --scene ${EX}/scenes/uniform-chute-2d.toml --engine lammps --out ${CMAKE_CURRENT_BINARY_DIR}/export-uniform)
granjump_cli_test(export_standing_jump_no_gate 2 "a standing_jump deck needs its outlet gate, exactly one of: --gate-opening M"
  export --scene ${EX}/scenes/jump-2d-h10.toml --out ${CMAKE_CURRENT_BINARY_DIR}/export-jump-export-standing-jump-no-gate)
granjump_cli_test(export_standing_jump 0 "outlet gate: fixed opening 0\\.2 m. 4445 flux samples. 10 snapshot dumps"
  export --scene ${EX}/scenes/jump-2d-h10.toml --gate-opening 0.2 --out ${CMAKE_CURRENT_BINARY_DIR}/export-jump-export-standing-jump)
granjump_cli_test(export_batch_missing_index 2 "case index '[^']*does-not-exist\\.toml': no such file"
  export --cases ${EX}/does-not-exist.toml --gate-opening 0.2 --out ${CMAKE_CURRENT_BINARY_DIR}/export-batch-x-export-batch-missing-index)
granjump_cli_test(export_batch_unknown_case 2 "--case 'no-such-case': not a case of"
  export --cases ${PROJECT_SOURCE_DIR}/data/validation/index.toml --case no-such-case --gate-opening 0.2
  --out ${CMAKE_CURRENT_BINARY_DIR}/export-batch-x-export-batch-unknown-case)
granjump_cli_test(export_batch_no_gate 2 "give the outlet gate for every case"
  export --cases ${PROJECT_SOURCE_DIR}/data/validation/index.toml --out ${CMAKE_CURRENT_BINARY_DIR}/export-batch-x-export-batch-no-gate)
granjump_cli_test(export_bad_engine 2 "--engine: yade not in" export --scene ${EX}/scenes/uniform-chute-2d.toml --engine yade --out ${CMAKE_CURRENT_BINARY_DIR}/export-x-export-bad-engine)
# granjump simulate (DEM): the peer-engine interfaces, input errors, and the quick standing jump end to end.
set(DEMDATA ${PROJECT_SOURCE_DIR}/tests/unit/dem/data)
granjump_cli_test(simulate_write_initial 0 "wrote 2000 initial grains"
  simulate --scene ${EX}/scenes/uniform-chute-2d.toml --write-initial ${CMAKE_CURRENT_BINARY_DIR}/dem-init.csv --steps 0)
granjump_cli_test(simulate_json_keys 0 "\"particle_steps_per_second\": [0-9.e+]+"
  simulate --scene ${EX}/scenes/uniform-chute-2d.toml --fidelity quick --steps 300 --threads 2 --format json)
granjump_cli_test(simulate_text 0 "mean velocity along the slope [0-9.]+ m/s"
  simulate --scene ${EX}/scenes/uniform-chute-2d.toml --fidelity quick --steps 100)
granjump_cli_test(simulate_dt_refused 2 "'run.dt_s' = 0\\.001 s is above 0\\.1 x the binary contact time"
  simulate --scene ${DEMDATA}/too-large-dt.toml)
granjump_cli_test(simulate_unknown_key 2 "unknown key 'grains.diameter'" simulate --scene ${DEMDATA}/unknown-key.toml)
granjump_cli_test(simulate_bad_fidelity 2 "'scene.fidelity' = 'ultra'"
  simulate --scene ${EX}/scenes/uniform-chute-2d.toml --fidelity ultra)
granjump_cli_test(simulate_jump_quick 0 "verdict: steady"
  simulate --scene ${EX}/scenes/jump-2d-h10.toml --fidelity quick --threads 1
  --snapshots ${CMAKE_CURRENT_BINARY_DIR}/dem-jump-quick --flux-csv ${CMAKE_CURRENT_BINARY_DIR}/dem-jump-quick.csv)
# the inflow boundary (manuals/dem.md "Inflow boundary"): a developed flow fed at x = 0 holds a steady jump; the
# entered flux is the target to the digits printed
granjump_cli_test(simulate_inflow 0 "inflow: 26\\.95 kg/s entered over [0-9.]+ s against the target 26\\.95 kg/s"
  simulate --scene ${EX}/scenes/inflow-2d.toml --threads 1
  --snapshots ${CMAKE_CURRENT_BINARY_DIR}/dem-inflow --flux-csv ${CMAKE_CURRENT_BINARY_DIR}/dem-inflow.csv)
set_tests_properties(cli.simulate_inflow PROPERTIES
  ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data;GRANJUMP_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")
# validate --design (issue 17 item 2): the engineer's case re-simulated; the inlet tuning brings F and h/d at the
# toe within 5 % of the case's (three runs here; a fourth allowed); under ASan (quickstart) the one-run variant
granjump_cli_test(validate_design 0 "\"within_tolerance\": true"
  validate --design ${EX}/design-check-2d.toml --tuning-runs 4 --format json
  --results ${CMAKE_CURRENT_BINARY_DIR}/design-check)
granjump_cli_test(validate_design_one_run 0 "\"seeds\": 1"
  validate --design ${EX}/design-check-2d.toml --tuning-runs 1 --format json
  --results ${CMAKE_CURRENT_BINARY_DIR}/design-check-1)
# --plan writes the first run's scene and simulates nothing; the strict steady test in the flow's scale beyond
# h/d 10 and never tighter than L/7: the catching dam's h/d 30 gives a drift limit of 3 d x 30/10 = 0.36 m (L/7 =
# 0.20 m) over 3 s x sqrt(3) = 5.196 s; the bundled case's h/d 5.24 keeps 3 s, its drift limit is L/7 = 1.039 m / 7
# = 0.148 m (size's 2-D L, printed by the same command), more than 3 d = 0.12 m
granjump_cli_test(validate_design_plan_drift 0 "\"strict_drift_max_m\": 0\\.36[0-9]*,"
  validate --design ${EX}/catching-dam.toml --plan --format json --results ${CMAKE_CURRENT_BINARY_DIR}/design-plan-cd)
granjump_cli_test(validate_design_plan_window 0 "\"strict_window_s\": 5\\.196[0-9]*"
  validate --design ${EX}/catching-dam.toml --plan --format json --results ${CMAKE_CURRENT_BINARY_DIR}/design-plan-cd2)
granjump_cli_test(validate_design_plan_thin 0 "strict steady test: drift < 0\\.148 m over 3 s"
  validate --design ${EX}/design-check-2d.toml --plan --results ${CMAKE_CURRENT_BINARY_DIR}/design-plan-thin)
# --prefill: the run starts as the jump (outlet open at t = 0) and is measured (3 s of CPU against 5 s)
granjump_cli_test(validate_design_prefill 0 "\"seeds\": 1"
  validate --design ${EX}/design-check-2d.toml --tuning-runs 1 --prefill --format json
  --results ${CMAKE_CURRENT_BINARY_DIR}/design-check-prefill)
# a finished run of the same scene is resumed, not simulated again (long design-scale runs survive an interruption)
add_test(NAME cli.validate_design_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/design_resume.sh ${GJ}
  ${EX}/design-check-2d.toml ${CMAKE_CURRENT_BINARY_DIR}/design-resume)
set_tests_properties(cli.validate_design cli.validate_design_one_run cli.validate_design_resume cli.validate_design_prefill PROPERTIES
  ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data;GRANJUMP_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")

# Validation and calibration (manuals/validation.md). synthetic-2d.csv: 30 cases drawn from the law with
# alpha 30, beta 1.3, gamma 39 and lognormal scatter (tests/cli/validation/make_synthetic.py).
set(VAL ${CMAKE_CURRENT_SOURCE_DIR}/validation)
granjump_cli_test(calibrate_synthetic 0 "coefficient set \\(2d\\): beta = 1\\.2[89][0-9]* \\(4\\.2\\), gamma = 39\\.[0-9]+"
  calibrate --data ${VAL}/synthetic-2d.csv --dim 2d --bootstrap 200)
granjump_cli_test(calibrate_writes_set 0 "wrote coefficient set 'dem' \\(2d\\)"
  calibrate --data ${VAL}/synthetic-2d.csv --dim 2d --bootstrap 0 --out ${CMAKE_CURRENT_BINARY_DIR}/calibrated-2d.toml)
granjump_cli_test(calibrate_subcritical_row 2 "case 'syn99': F = 0\\.9 <= 1: no standing jump"
  calibrate --data ${VAL}/subcritical-2d.csv --dim 2d)
granjump_cli_test(calibrate_too_few_rows 2 "0 usable 3d case\\(s\\). at least 5 are needed"
  calibrate --data ${VAL}/synthetic-2d.csv --dim 3d)
granjump_cli_test(validate_table_pass 0 "PASS +3-D L/h spans about 6-15"
  validate --table ${VAL}/facts-3d-in-range.csv)
granjump_cli_test(validate_table_fail 4 "FAIL +3-D L/h spans about 6-15"
  validate --table ${VAL}/facts-3d-too-long.csv)
granjump_cli_test(validate_needs_cases 2 "name the cases" validate)
granjump_cli_test(validate_table_3d_file 0 "3d [^ ]*reference-3d.toml"
  validate --table ${VAL}/facts-3d-in-range.csv --coefficients ${CMAKE_CURRENT_SOURCE_DIR}/reference-3d.toml)
granjump_cli_test(validate_two_3d_files 2 "two files for the same dimension"
  validate --table ${VAL}/facts-3d-in-range.csv --coefficients ${CMAKE_CURRENT_SOURCE_DIR}/reference-3d.toml
  --coefficients ${PROJECT_SOURCE_DIR}/data/coefficients/dem-3d.toml)
granjump_cli_test(validate_name_and_file 2 "cannot be combined"
  validate --table ${VAL}/facts-3d-in-range.csv --coefficients dem --coefficients ${CMAKE_CURRENT_SOURCE_DIR}/reference-3d.toml)
granjump_cli_test(validate_unknown_case 2 "--case 'nope': no such case" validate --case nope --results ${CMAKE_CURRENT_BINARY_DIR}/validate-unknown)
# The quick 2-D case end to end against its committed reference (issue 6, item 8). Its timeout is several
# times its wall time on the shared 2 cores at a load of 12 (issue 19, item 21): Release 26 s (8.5 s CPU),
# ASan + UBSan 200 s (60 s CPU; 120 s timed it out on a loaded machine).
set(QUICK_CASE_TIMEOUT 120)
if(GRANJUMP_SANITIZE)
  set(QUICK_CASE_TIMEOUT 900)
endif()
add_test(NAME cli.validate_quick_case_end_to_end
  COMMAND ${VAL}/quick_case.sh ${GJ} ${PROJECT_SOURCE_DIR}/data/validation/results/quick/cases/2d-z24-mb024-H10/result.csv
          ${CMAKE_CURRENT_BINARY_DIR}/validate-quick-case)
set_tests_properties(cli.validate_quick_case_end_to_end PROPERTIES TIMEOUT ${QUICK_CASE_TIMEOUT}
  ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
# The shipped DEM-calibrated sets are what `calibrate` gives on the committed results table.
add_test(NAME cli.calibration_reproduces_shipped_sets
  COMMAND ${VAL}/calibration_reproduces.sh ${GJ} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/calibration-reproduces)
# Every command block of README.md and manuals/*.md runs and prints what the manual says (issue 18, item 4;
# conventions in the script's header). Slow or MPI blocks are marked skip in the manual, with the reason.
add_test(NAME cli.manuals_check
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/manuals_check.py ${GJ} --root ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.manuals_check PROPERTIES TIMEOUT 900)
# The check itself fails on a drifted manual, naming file, line, the manual's and the binary's numbers.
set(DRIFT ${CMAKE_CURRENT_SOURCE_DIR}/manuals-check/drift.md)
add_test(NAME cli.manuals_check_catches_drifted_output COMMAND ${EXPECT} 1
  "manuals-check/drift.md:6: numbers differ \\(0\\.600 -> 0\\.470\\)"
  python3 ${CMAKE_CURRENT_SOURCE_DIR}/manuals_check.py ${GJ} --root ${PROJECT_SOURCE_DIR} ${DRIFT})
add_test(NAME cli.manuals_check_catches_drifted_prose COMMAND ${EXPECT} 1
  "manuals-check/drift.md:10: the prose says 11\\.05, which .* does not print"
  python3 ${CMAKE_CURRENT_SOURCE_DIR}/manuals_check.py ${GJ} --root ${PROJECT_SOURCE_DIR} ${DRIFT})
# Enum values in any case, on flags and in case/scene files (issue 18, item 3)
granjump_cli_test(size_enums_any_case 0 "^required dam height 7\\.710 m"
  size --case ${EX}/catching-dam.toml --dim 3D --format BRIEF ${REF3})
granjump_cli_test(size_case_file_dim_any_case 0 "^required dam height 7\\.710 m"
  size --case ${CMAKE_CURRENT_SOURCE_DIR}/catching-dam-upper-dim.toml --format brief ${REF3})
granjump_cli_test(sweep_enums_any_case 0 "method lhs" sweep --spec ${EX}/sweep-catching-dam.toml --samples 2000 --method LHS)
granjump_cli_test(simulate_enums_any_case 0 "fidelity quick"
  simulate --scene ${EX}/scenes/uniform-chute-2d.toml --fidelity QUICK --steps 10 --format TEXT)
# The documented scene defaults form a scene that runs (issue 19, item 15): only [run] steps = 10
granjump_cli_test(simulate_scene_defaults 0 "scene .*scene-defaults.toml \\(periodic_chute, 2d, fidelity paper\\)"
  simulate --scene ${CMAKE_CURRENT_SOURCE_DIR}/scene-defaults.toml)

# size --report and size --batch (issue 18): the report's numbers equal the JSON's (Markdown and HTML), the
# batch's rows equal single size calls, and their refusals.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME cli.size_report_numbers_equal_json
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/report_numbers.py ${GJ} ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/report-numbers)
add_test(NAME cli.size_batch_rows_equal_size
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/batch_matches_size.py ${GJ} ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/batch-matches-size)
set_tests_properties(cli.size_report_numbers_equal_json cli.size_batch_rows_equal_size PROPERTIES
  ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
granjump_cli_test(size_report_bad_extension 2 "--report '[^']*report\\.pdf': unknown report format '\\.pdf'"
  size --case ${EX}/catching-dam.toml --report ${CMAKE_CURRENT_BINARY_DIR}/report.pdf)
granjump_cli_test(size_report_no_dir 2 "--report '[^']*': no such directory"
  size --case ${EX}/catching-dam.toml --report ${CMAKE_CURRENT_BINARY_DIR}/does-not-exist/report.md)
granjump_cli_test(size_report_written 0 "calculation report: .*report-demo\\.md \\(figure .*report-demo-flow\\.svg\\)"
  size --case ${EX}/catching-dam.toml --report ${CMAKE_CURRENT_BINARY_DIR}/report-demo.md --format brief)
granjump_cli_test(size_rho_bulk_relation 0 "bulk density phi rho_p +300 kg/m\\^3 \\(phi = rho_bulk / rho_p = 300 / 917 = 0\\.327154\\)"
  size --dim 3d --h 1.5 --u 18 --rho-bulk 300 --rho-p 917 --slope-deg 28 --d 0.05 --mu-b 0.3)
granjump_cli_test(size_rho_bulk_inconsistent 2 "rho_bulk \\(--rho-bulk\\) = 300 kg/m\\^3 but phi \\(--phi\\) x rho_p \\(--rho-p\\) = 0\\.45 x 917"
  size --case ${EX}/catching-dam.toml --phi 0.45 --rho-bulk 300 --rho-p 917)
granjump_cli_test(size_batch_needs_out 2 "--batch needs --out" size --batch ${EX}/batch/cases.csv)
granjump_cli_test(size_batch_summary 0 "7 case\\(s\\): 4 ok, 1 no jump, 2 input error\\(s\\)"
  size --batch ${EX}/batch/cases.csv --out ${CMAKE_CURRENT_BINARY_DIR}/batch-results.csv)
granjump_cli_test(size_batch_missing 2 "--batch: no such file"
  size --batch ${EX}/does-not-exist.csv --out ${CMAKE_CURRENT_BINARY_DIR}/batch-x.csv)
# The HTML report in a real browser engine (Debian chromium-headless-shell, not in quickstart's list: its
# install, ~50 s, does not fit the CI budget): screenshot and PDF, not blank, figure drawn. Skipped (77)
# where the browser is missing; its output for the example is committed in examples/report/.
add_test(NAME cli.size_report_renders_in_chromium
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_render.sh ${GJ} ${CMAKE_CURRENT_BINARY_DIR}/report-render)
set_tests_properties(cli.size_report_renders_in_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
# The engine's contact side files end to end (issue 16 item 2): simulate a quick standing jump with snapshots,
# then measure --budget has every term and a residual within its noise and 5 % of the flux in.
add_test(NAME cli.simulate_contacts_budget COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/contacts_budget.sh ${GJ}
  ${EX}/scenes/jump-2d-h10.toml ${CMAKE_CURRENT_BINARY_DIR}/contacts-budget 0.24)
set_tests_properties(cli.simulate_contacts_budget PROPERTIES ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
