# DEM tests with textbook answers (docs/dem.md section 6). Small systems: the DEM share of CTest stays
# well under five minutes on two cores.
add_executable(segmix_dem_tests
  test_contact_kernels.cpp
  test_collisions.cpp
  test_shear_cell.cpp
  test_restart.cpp
  test_team.cpp
  test_neighbours.cpp
  test_progress.cpp
  test_dem_params.cpp
  test_pair_kernels.cpp
  test_gradient_diffusivity.cpp
  test_forcing.cpp
  test_rough_walls.cpp
)
target_link_libraries(segmix_dem_tests PRIVATE segmix_dem GTest::gtest_main segmix_warnings)
# test_team.cpp tests the engine's private thread team (src/dem/detail).
target_include_directories(segmix_dem_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/dem)
target_compile_definitions(segmix_dem_tests PRIVATE SEGMIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(segmix_dem_tests PROPERTIES LABELS "dem" DISCOVERY_TIMEOUT 60)

# End-to-end tests of `segmix dem` (needs the lead's segmix executable target).
if(TARGET segmix)
  add_executable(segmix_dem_cli_tests test_dem_cli.cpp)
  target_link_libraries(segmix_dem_cli_tests PRIVATE segmix_core nlohmann_json::nlohmann_json
                        GTest::gtest_main segmix_warnings)
  target_compile_definitions(segmix_dem_cli_tests PRIVATE SEGMIX_EXE="$<TARGET_FILE:segmix>"
                             SEGMIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(segmix_dem_cli_tests segmix)
  gtest_discover_tests(segmix_dem_cli_tests PROPERTIES LABELS "dem" DISCOVERY_TIMEOUT 60)
endif()
