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
