include(GoogleTest)

# Unit and convergence tests of the continuum core (physics, config, numerics, io).
add_executable(segmix_unit_tests
  unit/test_closures.cpp
  unit/test_case_reader.cpp
  unit/test_key_tables.cpp
  unit/test_exact_solutions.cpp
  unit/test_fv1d.cpp
  unit/test_convergence.cpp
  unit/test_transient.cpp
  unit/test_segregation_index.cpp
  unit/test_json_result.cpp
)
target_link_libraries(segmix_unit_tests PRIVATE segmix_core GTest::gtest_main segmix_warnings)
gtest_discover_tests(segmix_unit_tests PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)

# End-to-end tests of the segmix executable: bad input, output files, shipped cases.
add_executable(segmix_cli_tests cli/test_cli.cpp cli/test_cases.cpp cli/test_outputs.cpp
  cli/test_transient_file.cpp
  cli/test_hardening.cpp)
target_link_libraries(segmix_cli_tests PRIVATE segmix_core GTest::gtest_main segmix_warnings)
target_compile_definitions(segmix_cli_tests PRIVATE
  SEGMIX_EXE="$<TARGET_FILE:segmix>" SEGMIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(segmix_cli_tests segmix)
gtest_discover_tests(segmix_cli_tests PROPERTIES LABELS "cli" DISCOVERY_TIMEOUT 60)

# No lost data (docs/output-safety.md): full disks, colliding outputs, locks, restarts, signals.
add_executable(segmix_output_safety_tests cli/test_output_safety.cpp)
target_link_libraries(segmix_output_safety_tests PRIVATE segmix_core GTest::gtest_main
                      segmix_warnings)
target_compile_definitions(segmix_output_safety_tests PRIVATE
  SEGMIX_EXE="$<TARGET_FILE:segmix>" SEGMIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(segmix_output_safety_tests segmix)
gtest_discover_tests(segmix_output_safety_tests PROPERTIES LABELS "safety" DISCOVERY_TIMEOUT 60)

# docs/cases.md's key tables are generated from the code's (scripts/gen_case_docs.sh).
add_test(NAME Docs.CaseKeysUpToDate
         COMMAND ${CMAKE_COMMAND} -DSEGMIX=$<TARGET_FILE:segmix>
                 -DDOC=${PROJECT_SOURCE_DIR}/docs/cases.md
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_case_docs.cmake)
set_tests_properties(Docs.CaseKeysUpToDate PROPERTIES LABELS "cli")

add_subdirectory(dem)

# LAMMPS export and LAMMPS/LIGGGHTS dump readers (label "lammps").
add_subdirectory(lammps)

# The 2D solver's tests (label "2d"), including the 1-vs-2-rank agreement under mpirun.
add_subdirectory(numerics2d)

# The continuum-vs-DEM comparison (label "compare").
add_subdirectory(compare)

# Real clients (pvpython, h5py) open the outputs (labels "paraview" and "live").
add_subdirectory(paraview)

# Generated adversarial inputs: no crash, no hang, no exit 0 on nonsense (label "adversarial").
add_subdirectory(adversarial)

# The installed tree and the man pages (label "packaging").
add_subdirectory(packaging)
