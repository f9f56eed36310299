# export: granjump scenes written for peer DEM engines (LAMMPS decks, batches of them). Uses dem/ (scenes,
# grains, the contact law's numbers) and core/; runs nothing.
target_sources(granjump PRIVATE
  lammps_deck.cpp)
