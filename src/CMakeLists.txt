include(${PROJECT_SOURCE_DIR}/cmake/SegmixVersion.cmake)

# segmix_core: physics closures, case handling, I/O and the 1D continuum numerics.
add_library(segmix_core
  physics/closures.cpp
  physics/segregation_field.cpp
  physics/exact_solutions.cpp
  physics/segregation_index.cpp
  config/case_reader.cpp
  config/key_table.cpp
  config/case.cpp
  config/calibration_envelope.cpp
  config/resources.cpp
  io/atomic_output.cpp
  io/output_guard.cpp
  io/interrupt.cpp
  io/hdf5_writer.cpp
  io/hdf5_group.cpp
  io/profile_csv.cpp
  io/json_summary.cpp
  io/schema.cpp
  io/xdmf.cpp
  io/vtk_xml.cpp
  io/transient_file.cpp
  io/dump_reader.cpp
  numerics/segregation_diffusion_1d.cpp
  numerics/steady_newton.cpp
  numerics/cvode_bdf.cpp
  numerics/detail/fast_serial_kernels.cpp
  numerics/continuum_1d.cpp
)
add_library(segmix::core ALIAS segmix_core)
add_dependencies(segmix_core segmix_version)
# Installed as segmix::core, the same name as the in-tree alias.
set_target_properties(segmix_core PROPERTIES EXPORT_NAME core)
target_include_directories(segmix_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(segmix_core PRIVATE ${SEGMIX_GENERATED_DIR})
# hdf5::hdf5 is the MPI build (see the top-level find), whose hdf5.h includes mpi.h: MPI::MPI_C.
target_link_libraries(segmix_core
  PUBLIC fmt::fmt tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
         hdf5::hdf5 MPI::MPI_C
         SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunlinsolband_shared
         SUNDIALS::sunmatrixband_shared
  PRIVATE $<BUILD_INTERFACE:segmix_warnings>)

# The DEM module (src/dem) defines segmix_dem.
add_subdirectory(dem)

# The 2D solver (src/numerics2d) defines segmix_2d.
add_subdirectory(numerics2d)

# segmix_compare: the continuum model against DEM runs (statistics, least squares with Eigen).
add_library(segmix_compare
  compare/least_squares.cpp
  compare/statistics.cpp
  compare/dem_record.cpp
  compare/source_record.cpp
  compare/comparison.cpp
  compare/dem_versus.cpp
  compare/calibration.cpp
)
add_library(segmix::compare ALIAS segmix_compare)
set_target_properties(segmix_compare PROPERTIES EXPORT_NAME compare)
target_link_libraries(segmix_compare PUBLIC segmix_core segmix_dem Eigen3::Eigen
                      PRIVATE $<BUILD_INTERFACE:segmix_warnings>)

# segmix_cli: the subcommands; the executable only dispatches to them.
add_library(segmix_cli
  cli/common.cpp
  cli/cmd_steady.cpp
  cli/cmd_run.cpp
  cli/cmd_sweep.cpp
  cli/cmd_dem.cpp
  cli/cmd_compare.cpp
  cli/cmd_calibrate.cpp
  cli/cmd_dem_export.cpp
  cli/cmd_keys.cpp
)
add_library(segmix::cli ALIAS segmix_cli)
set_target_properties(segmix_cli PROPERTIES EXPORT_NAME cli)
# --plot runs scripts/plot_compare.py: from the source tree, or as installed.
target_compile_definitions(segmix_cli PRIVATE
  SEGMIX_SCRIPT_DIR="${PROJECT_SOURCE_DIR}/scripts"
  SEGMIX_INSTALLED_SCRIPT_DIR="${CMAKE_INSTALL_FULL_DATADIR}/segmix/scripts")
target_link_libraries(segmix_cli PUBLIC segmix_core segmix_dem segmix_2d segmix_compare CLI11::CLI11
                      PRIVATE $<BUILD_INTERFACE:segmix_warnings>)

add_executable(segmix app/main.cpp)
target_link_libraries(segmix PRIVATE segmix_cli $<BUILD_INTERFACE:segmix_warnings>)

install(TARGETS segmix_core segmix_compare segmix_cli EXPORT segmixTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS segmix RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot_compare.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/segmix/scripts)
