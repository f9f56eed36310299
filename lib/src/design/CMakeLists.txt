# design: the dam-sizing query (case files, validation, the chain, reports). Uses core; no DEM.
target_sources(granjump PRIVATE
  chain.cpp
  dam.cpp
  report.cpp)
