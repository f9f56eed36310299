# core: Froude numbers, the scaling law, the augmented Belanger balance, coefficient sets,
# errors. Pure computation on numbers; no CLI, no reports, no DEM.
target_sources(granjump PRIVATE
  flow.cpp
  scaling_law.cpp
  jump_balance.cpp
  coefficients.cpp
  atomic_file.cpp)
