# segmix_2d: the 2D (x-y) continuum solver on PETSc DMDA, integrated by CVODE on PETSc vectors.
# Physics (transport_2d, velocity_field) is plain C++; petsc_runtime and cvode_petsc are the
# adapters; continuum_2d is the case driver and output_2d the HDF5/XDMF writer.
add_library(segmix_2d
  case_2d.cpp
  velocity_field.cpp
  transport_2d.cpp
  petsc_runtime.cpp
  cvode_petsc.cpp
  detail/petsc_vector_kernels.cpp
  continuum_2d.cpp
  output_2d.cpp
  run_command.cpp
)
add_library(segmix::numerics2d ALIAS segmix_2d)
# Installed as segmix::numerics2d, the same name as the in-tree alias.
set_target_properties(segmix_2d PROPERTIES EXPORT_NAME numerics2d)
target_link_libraries(segmix_2d
  PUBLIC segmix_core PkgConfig::PETSC MPI::MPI_CXX SUNDIALS::cvode_shared
         SUNDIALS::nvecpetsc_shared SUNDIALS::sunlinsolspgmr_shared
  PRIVATE $<BUILD_INTERFACE:segmix_warnings>)
install(TARGETS segmix_2d EXPORT segmixTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
