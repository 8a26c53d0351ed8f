# Tests of the 2D solver (label "2d"). One rank each, except segmix_2d_mpi_agreement which runs
# under mpirun with 2 ranks and compares against a 1-rank solve inside the same job.
add_executable(segmix_2d_tests
  main_petsc.cpp
  test_operator_2d.cpp
  test_convergence_2d.cpp
  test_driver_2d.cpp
  test_case_2d.cpp
  test_velocity_file.cpp
)
target_link_libraries(segmix_2d_tests PRIVATE segmix_2d GTest::gtest segmix_warnings)
gtest_discover_tests(segmix_2d_tests PROPERTIES LABELS "2d" DISCOVERY_TIMEOUT 60)

add_executable(segmix_2d_mpi_tests main_petsc.cpp test_mpi_agreement.cpp)
target_link_libraries(segmix_2d_mpi_tests PRIVATE segmix_2d GTest::gtest segmix_warnings)
add_test(NAME segmix_2d_mpi_agreement
         COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe --allow-run-as-root
                 $<TARGET_FILE:segmix_2d_mpi_tests>)
set_tests_properties(segmix_2d_mpi_agreement PROPERTIES LABELS "2d;mpi" TIMEOUT 300 PROCESSORS 2)

# The shipped 2D cases through the segmix executable, against cases/2d/*.expected.json.
add_executable(segmix_2d_case_tests test_cases_2d.cpp)
target_link_libraries(segmix_2d_case_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main
                      segmix_warnings)
target_compile_definitions(segmix_2d_case_tests PRIVATE
  SEGMIX_EXE="$<TARGET_FILE:segmix>" SEGMIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(segmix_2d_case_tests segmix)
gtest_discover_tests(segmix_2d_case_tests PROPERTIES LABELS "2d;cases" DISCOVERY_TIMEOUT 60)

# segmix run on 2D cases through the executable (HDF5/XDMF output, mpirun -n 2, PETSc options,
# velocity files).
add_executable(segmix_2d_cli_tests test_cli_2d.cpp)
target_link_libraries(segmix_2d_cli_tests PRIVATE segmix_core nlohmann_json::nlohmann_json
                      GTest::gtest_main segmix_warnings)
target_compile_definitions(segmix_2d_cli_tests PRIVATE
  SEGMIX_EXE="$<TARGET_FILE:segmix>" MPIEXEC="${MPIEXEC_EXECUTABLE}")
add_dependencies(segmix_2d_cli_tests segmix)
gtest_discover_tests(segmix_2d_cli_tests PROPERTIES LABELS "2d;cli" DISCOVERY_TIMEOUT 60)
