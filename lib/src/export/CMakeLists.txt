# export: granjump scenes written for peer DEM engines (LAMMPS decks, batches of them). Uses dem/ (scenes,
# grains, the contact law's numbers), validation/ (the case index) and core/; runs nothing.
target_sources(granjump PRIVATE
  lammps_batch.cpp
  lammps_deck.cpp)
