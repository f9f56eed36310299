# validation: the results table (CSV), calibration of alpha, beta, gamma (NLopt, bootstrap), the
# paper-fact checker. Reads results; never runs the DEM or the measurement itself.
target_sources(granjump PRIVATE
  results_table.cpp
  calibration.cpp
  paper_facts.cpp
  case_set.cpp)
