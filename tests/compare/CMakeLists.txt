# Tests of the continuum-vs-DEM comparison: statistics with closed-form answers, and
# `segmix compare` end to end (a continuum run dressed as a DEM run, bad input, the shipped run).
add_executable(segmix_compare_tests test_statistics.cpp test_compare_cli.cpp
               test_calibrate.cpp)
target_link_libraries(segmix_compare_tests PRIVATE segmix_compare nlohmann_json::nlohmann_json
                      GTest::gtest_main segmix_warnings)
target_compile_definitions(segmix_compare_tests PRIVATE SEGMIX_EXE="$<TARGET_FILE:segmix>"
                           SEGMIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(segmix_compare_tests segmix)
gtest_discover_tests(segmix_compare_tests PROPERTIES LABELS "compare" DISCOVERY_TIMEOUT 60)

# Every shipped comparison of the reference campaign recomputed from its stored DEM data.
find_program(SEGMIX_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SEGMIX_SYSTEM_PYTHON)
  add_test(NAME campaign_comparisons_keep_their_recorded_figures
           COMMAND ${SEGMIX_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_campaign.py
                   $<TARGET_FILE:segmix> ${PROJECT_SOURCE_DIR})
  set_tests_properties(campaign_comparisons_keep_their_recorded_figures PROPERTIES
                       LABELS "compare" TIMEOUT 600)
  # The validation figures from one command on the shipped data, read back and checked.
  add_test(NAME validation_figures_come_from_the_shipped_data
           COMMAND ${SEGMIX_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_figures.py
                   $<TARGET_FILE:segmix> ${PROJECT_SOURCE_DIR})
  set_tests_properties(validation_figures_come_from_the_shipped_data PROPERTIES
                       LABELS "compare" TIMEOUT 600)
endif()
