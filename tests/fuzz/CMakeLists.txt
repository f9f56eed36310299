# libFuzzer targets (issue 8): build with clang and -DGRANJUMP_FUZZ=ON (implies GRANJUMP_SANITIZE:
# ASan + UBSan). Each target replays its committed seed corpus as a ctest; run_fuzzers.sh fuzzes each
# for a bounded time (./quickstart test does).
# granjump_fuzz_target(<name> <corpus dir> <dictionary> <source>...)
set(GRANJUMP_FUZZ_TARGETS "" CACHE INTERNAL "fuzz targets, for run_fuzzers.sh")
function(granjump_fuzz_target name corpus dict)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE granjump::granjump granjump_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
  # Replays every seed once (-runs=0 after loading the corpus): a fast regression of the fuzzed contract.
  add_test(NAME fuzz.${name}.seeds COMMAND ${name} -runs=0 -timeout=10 ${seeds})
  set_tests_properties(fuzz.${name}.seeds PROPERTIES ENVIRONMENT "GRANJUMP_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
  set(GRANJUMP_FUZZ_TARGETS "${GRANJUMP_FUZZ_TARGETS};${name}:${seeds}:${CMAKE_CURRENT_SOURCE_DIR}/${dict}"
      CACHE INTERNAL "fuzz targets, for run_fuzzers.sh")
endfunction()

granjump_fuzz_target(fuzz_case_file case_file case_file.dict case_file_fuzz.cpp)
granjump_fuzz_target(fuzz_coefficients coefficients coefficients.dict coefficients_fuzz.cpp)
granjump_fuzz_target(fuzz_sweep_spec sweep_spec sweep_spec.dict sweep_spec_fuzz.cpp)
granjump_fuzz_target(fuzz_scene scene scene.dict scene_fuzz.cpp)
granjump_fuzz_target(fuzz_snapshot snapshot snapshot.dict snapshot_fuzz.cpp)

# The list run_fuzzers.sh reads: one "<executable>:<seed dir>:<dictionary>" per line.
set(lines "")
foreach(entry IN LISTS GRANJUMP_FUZZ_TARGETS)
  if(entry)
    string(REPLACE ":" ";" parts "${entry}")
    list(GET parts 0 exe)
    list(GET parts 1 seeds)
    list(GET parts 2 dict)
    string(APPEND lines "$<TARGET_FILE:${exe}>:${seeds}:${dict}\n")
  endif()
endforeach()
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/fuzz-targets.txt CONTENT "${lines}")
