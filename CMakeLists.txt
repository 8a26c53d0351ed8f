# segmix: segregation-advection-diffusion in confined granular shear flows.
# Layout: include/segmix/<part>/ mirrors src/<part>/ (physics, numerics, config, io, dem, cli).
cmake_minimum_required(VERSION 3.25)
project(segmix VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SEGMIX_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SEGMIX_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(SEGMIX_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(SEGMIX_WERROR "Treat warnings as errors" OFF)

include(GNUInstallDirs)

# ---- dependencies, each through its own CMake config or pkg-config ----------------------------
find_package(SUNDIALS 6 REQUIRED CONFIG)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(tomlplusplus REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)

if(HDF5_IS_PARALLEL)
  message(STATUS "segmix: HDF5 is the MPI build; output is gathered to rank 0 either way")
endif()

# Warnings and sanitizers apply to segmix's own targets only (an interface target they link).
add_library(segmix_warnings INTERFACE)
target_compile_options(segmix_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${SEGMIX_WERROR}>:-Werror>)
if(SEGMIX_SANITIZE)
  target_compile_options(segmix_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(segmix_warnings INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(src)

if(SEGMIX_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED CONFIG)
  add_subdirectory(tests)
endif()
if(SEGMIX_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED CONFIG)
  add_subdirectory(bench)
endif()

# ---- install and export so another project can find_package(segmix) -------------------------
include(CMakePackageConfigHelpers)
install(DIRECTORY include/segmix DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT segmixTargets NAMESPACE segmix:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/segmix)
configure_package_config_file(cmake/segmixConfig.cmake.in ${CMAKE_BINARY_DIR}/segmixConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/segmix)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/segmixConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/segmixConfig.cmake ${CMAKE_BINARY_DIR}/segmixConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/segmix)
