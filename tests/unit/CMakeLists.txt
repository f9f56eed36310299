# One test executable per library module; add a line per new module.
granjump_unit_test(core_test core/flow_test.cpp core/scaling_law_test.cpp core/jump_balance_test.cpp
  core/coefficients_test.cpp core/csv_record_test.cpp)
granjump_unit_test(design_test design/dam_test.cpp design/case_file_test.cpp design/bulk_density_test.cpp
  design/calculation_report_test.cpp design/batch_test.cpp)
granjump_unit_test(uncertainty_test uncertainty/distribution_test.cpp uncertainty/statistics_test.cpp
  uncertainty/sampling_test.cpp uncertainty/sweep_test.cpp uncertainty/balance_largest_root_test.cpp
  uncertainty/plot_test.cpp)
granjump_unit_test(dem_test dem/engine_test.cpp dem/scene_test.cpp dem/dem_threads_test.cpp dem/outlet_test.cpp
  dem/inflow_test.cpp
  dem/contacts_test.cpp)
target_link_libraries(dem_test PRIVATE OpenMP::OpenMP_CXX)  # dem_threads_test: a nested region (a team smaller than asked)
granjump_unit_test(validation_test validation/results_table_test.cpp validation/calibration_test.cpp
  validation/paper_facts_test.cpp validation/case_set_test.cpp validation/closure_check_test.cpp
  validation/closure_calibration_test.cpp validation/design_check_test.cpp)
granjump_unit_test(measure_test measure/coarse_grain_test.cpp measure/signal_test.cpp measure/measure_test.cpp
  measure/budget_test.cpp)
granjump_unit_test(export_test export/lammps_deck_test.cpp export/lammps_standing_jump_test.cpp
  export/lammps_contact_law_test.cpp)
