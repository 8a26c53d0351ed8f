# libFuzzer targets (configure with CXX=clang++ -DSEGMIX_FUZZ=ON; run: scripts/fuzz.sh). Each
# feeds arbitrary bytes to one input reader; fuzz_support.hpp states the contract they check.
foreach(target IN ITEMS fuzz_case fuzz_profile_csv fuzz_velocity_csv fuzz_velocity_h5)
  add_executable(segmix_${target} ${target}.cpp)
  target_link_libraries(segmix_${target} PRIVATE segmix_core segmix_dem segmix_2d segmix_warnings)
  target_link_options(segmix_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
