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
set(SEGMIX_SANITIZE OFF CACHE STRING "Sanitizers: OFF, ON (= address,undefined) or thread")
set_property(CACHE SEGMIX_SANITIZE PROPERTY STRINGS OFF ON thread)
option(SEGMIX_FUZZ "Build the libFuzzer targets in fuzz/ (clang; implies address,undefined)" OFF)
option(SEGMIX_WERROR "Treat warnings as errors" OFF)

include(GNUInstallDirs)

# ---- dependencies, each through its own CMake config or pkg-config ----------------------------
find_package(SUNDIALS 6 REQUIRED CONFIG)
# One HDF5 per process: PETSc (Debian's petsc-dev) links the MPI build of HDF5, so segmix links
# that same build; with the serial one as well the process would load two HDF5 libraries.
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # segmix_compare's least squares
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
else()
  message(WARNING "segmix: found a serial HDF5; if PETSc links an MPI HDF5 the process loads both")
endif()

# Warnings and sanitizers apply to segmix's own targets only (an interface target they link).
add_library(segmix_warnings INTERFACE)
target_compile_options(segmix_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${SEGMIX_WERROR}>:-Werror>)
string(TOUPPER "${SEGMIX_SANITIZE}" _segmix_sanitize)
if(NOT _segmix_sanitize MATCHES "^(OFF|ON|THREAD|0|1|FALSE|TRUE|NO|YES)$")
  message(FATAL_ERROR "SEGMIX_SANITIZE=${SEGMIX_SANITIZE}: use OFF, ON (address,undefined) or thread")
endif()
if(_segmix_sanitize STREQUAL "THREAD")
  target_compile_options(segmix_warnings INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(segmix_warnings INTERFACE -fsanitize=thread)
elseif(SEGMIX_SANITIZE)
  target_compile_options(segmix_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(segmix_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(SEGMIX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR SEGMIX_SANITIZE)
    message(FATAL_ERROR "SEGMIX_FUZZ needs clang (CXX=clang++) and SEGMIX_SANITIZE=OFF")
  endif()
  # Coverage instrumentation for every segmix library; the fuzz executables add the driver.
  # Undefined behaviour aborts, so the fuzzer records the input instead of printing on.
  target_compile_options(segmix_warnings INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(segmix_warnings INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(src)
# Licence, docs, cases and man pages (before tests/: the man-page test needs SEGMIX_HELP2MAN).
include(cmake/packaging.cmake)
if(SEGMIX_FUZZ)
  add_subdirectory(fuzz)
endif()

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
