# segmix-bench: the continuum solver's speed goals, as benchmarks.
add_executable(segmix-bench segmix_bench.cpp)
target_link_libraries(segmix-bench PRIVATE segmix_core benchmark::benchmark segmix_warnings)

add_subdirectory(dem)

# The 2D solver's benchmark (400 x 100, 1 and 2 ranks).
add_subdirectory(numerics2d)
