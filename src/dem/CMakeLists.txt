# segmix_dem: the companion discrete-element module (docs/dem.md): contact kernels, the engine
# (SoA particles, cell lists + Verlet skin, contact history, symplectic Euler), the shear cell
# (fill, settle, shear, measurements) and its I/O (HDF5, VTP snapshots, checkpoints).
option(SEGMIX_DEM_NATIVE "Compile the DEM hot loops for the build machine (-march=native)" OFF)

add_library(segmix_dem
  particles.cpp
  forces.cpp
  forcing.cpp
  lazy_zero_array.cpp
  neighbours.cpp
  scheduler.cpp
  engine.cpp
  params.cpp
  measurements.cpp
  shear_cell.cpp
  checkpoint.cpp
  output.cpp
  run.cpp
  restart.cpp
  export_lammps.cpp
  detail/team.cpp
  detail/pair_forces_avx512.cpp
)
add_library(segmix::dem ALIAS segmix_dem)
# Installed as segmix::dem, the same name as the in-tree alias.
set_target_properties(segmix_dem PROPERTIES EXPORT_NAME dem)
target_include_directories(segmix_dem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(segmix_dem PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(segmix_dem
  PUBLIC segmix_core Threads::Threads
  PRIVATE $<BUILD_INTERFACE:segmix_warnings>)
# The contact loop is the hot spot: -O3 lets GCC unroll and schedule it; no fast-math (the
# bitwise thread-count independence and restart equality rely on strict IEEE arithmetic).
target_compile_options(segmix_dem PRIVATE $<$<CONFIG:Release>:-O3>
                       $<$<BOOL:${SEGMIX_DEM_NATIVE}>:-march=native>)

# Pass B (engine.cpp) is compiled twice, for baseline x86-64 and for AVX-512 (target_clones).
# AVX-512F has fused multiply-adds of its own, and GCC contracts a * b + c into one where it may
# (-ffp-contract=fast, its default): the AVX-512 clone would then round differently from the
# baseline one, and a trajectory would depend on the CPU. Contraction off keeps the two clones
# the same IEEE operations, so `dem.pair_kernel = scalar` is bitwise reproducible on any x86-64.
set_source_files_properties(engine.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# The same for the neighbour search's test (neighbours.cpp, also cloned): contracted, the AVX-512
# clone could list a pair at the skin's edge that the baseline one does not.
set_source_files_properties(neighbours.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")

# GCC 12's own AVX-512 intrinsics (_mm512_sqrt_pd and others start from _mm512_undefined_pd, a
# self-initialised variable) trip -Wmaybe-uninitialized once inlined; nothing of ours, and a
# pragma does not reach the header's inlined code.
set_source_files_properties(detail/pair_forces_avx512.cpp PROPERTIES
                            COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>")

install(TARGETS segmix_dem EXPORT segmixTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
