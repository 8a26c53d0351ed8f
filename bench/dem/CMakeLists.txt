# segmix-dem-bench: DEM engine throughput on the standard shear cell.
add_executable(segmix-dem-bench dem_bench.cpp)
target_link_libraries(segmix-dem-bench PRIVATE segmix_dem segmix_warnings)
