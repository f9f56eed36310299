# Peer-engine equivalence (issue 7, item 3): a small periodic chute exported with `granjump export`, run by
# LAMMPS under MPI (2 ranks), and the same scene run by granjump's engine; mean velocity along the slope and
# flow depth (twice the mean grain-centre height) must agree within 2 % after the same simulated time.
# Needs Debian `lammps` and `openmpi-bin` (./quickstart installs them).
add_executable(peers_compare compare.cpp)
target_link_libraries(peers_compare PRIVATE granjump::granjump granjump_warnings)

foreach(case IN ITEMS small-chute-2d small-chute-3d)
  add_test(NAME peers.lammps_equivalence_${case}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lammps_equivalence.sh $<TARGET_FILE:granjump_cli>
            $<TARGET_FILE:peers_compare> ${CMAKE_CURRENT_SOURCE_DIR}/${case}.toml
            ${CMAKE_CURRENT_BINARY_DIR}/${case})
  set_tests_properties(peers.lammps_equivalence_${case} PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE
    ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
endforeach()

# The exported contact law in LAMMPS itself: binary collisions rebound as granjump's law does (1 rank).
add_test(NAME peers.lammps_binary_collision
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lammps_collision.sh $<TARGET_FILE:peers_compare>
          ${CMAKE_CURRENT_BINARY_DIR}/collision)
set_tests_properties(peers.lammps_binary_collision PROPERTIES TIMEOUT 60)

# The standing-jump export (issue 7): granjump records its outlet gate on a small scene, LAMMPS replays it under
# MPI (2 ranks); the deck's refill, outlet removal, grain balance and snapshot dumps are checked.
add_test(NAME peers.lammps_standing_jump
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lammps_standing_jump.sh $<TARGET_FILE:granjump_cli>
          $<TARGET_FILE:peers_compare> ${CMAKE_CURRENT_SOURCE_DIR}/small-jump-2d.toml
          ${CMAKE_CURRENT_BINARY_DIR}/small-jump-2d)
set_tests_properties(peers.lammps_standing_jump PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE
  ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")

# The batch export (issue 7): one deck per case of the validation index, job scripts that visit every case.
# No LAMMPS needed (run_all.sh runs with stand-in commands), hence not a peers.* test.
add_test(NAME cli.export_lammps_batch
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/export_batch.sh $<TARGET_FILE:granjump_cli>
          ${PROJECT_SOURCE_DIR}/data/validation/index.toml ${CMAKE_CURRENT_BINARY_DIR}/batch)
set_tests_properties(cli.export_lammps_batch PROPERTIES TIMEOUT 60
  ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
