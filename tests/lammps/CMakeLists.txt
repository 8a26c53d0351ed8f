# LAMMPS export and dump-reader tests (label "lammps"). The tests that run LAMMPS skip, with the
# reason, when `lmp` is not installed (Debian package lammps; scripts/bootstrap.sh installs it).
find_program(SEGMIX_LMP_EXECUTABLE lmp)
add_executable(segmix_lammps_tests test_export_lammps.cpp test_dump_reader.cpp
               test_dump_record.cpp)
target_link_libraries(segmix_lammps_tests PRIVATE segmix_dem segmix_compare
                      nlohmann_json::nlohmann_json GTest::gtest_main segmix_warnings)
target_compile_definitions(segmix_lammps_tests PRIVATE
  SEGMIX_LMP="$<IF:$<BOOL:${SEGMIX_LMP_EXECUTABLE}>,${SEGMIX_LMP_EXECUTABLE},>"
  SEGMIX_EXE="$<TARGET_FILE:segmix>" SEGMIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(segmix_lammps_tests segmix)
gtest_discover_tests(segmix_lammps_tests PROPERTIES LABELS "lammps" DISCOVERY_TIMEOUT 60)
