# validation: the results table (CSV), calibration of alpha, beta, gamma (NLopt, bootstrap), the
# paper-fact checker, the case set, and validation mode (validate.cpp), which orchestrates the DEM
# (dem/) and the measurement (measure/) through their public headers and contains no physics of theirs.
target_sources(granjump PRIVATE
  results_table.cpp
  calibration.cpp
  paper_facts.cpp
  case_set.cpp
  validate.cpp
  closure_check.cpp
  closure_calibration.cpp
  design_check.cpp
  plot.cpp)
