# Uncertainty sweeps: distributions, samplers, statistics, Sobol indices, the chain sweep, plots.
target_sources(granjump PRIVATE
  distribution.cpp
  sampling.cpp
  statistics.cpp
  sensitivity.cpp
  spec.cpp
  chain_model.cpp
  sweep.cpp
  plot.cpp)
