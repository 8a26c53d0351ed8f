# segmix-dem-bench: DEM engine throughput on the standard shear cell.
add_executable(segmix-dem-bench dem_bench.cpp)
target_link_libraries(segmix-dem-bench PRIVATE segmix_dem segmix_warnings)

# segmix-core-to-core: the cache-line round trip between two CPUs (the VM's placement of them).
add_executable(segmix-core-to-core core_to_core.cpp)
target_link_libraries(segmix-core-to-core PRIVATE segmix_warnings Threads::Threads)
