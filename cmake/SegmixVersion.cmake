# ${SEGMIX_GENERATED_DIR}/segmix/version.hpp: the segmix version, the git commit of the source
# tree (`git describe --dirty`, "unknown" outside a git checkout) and the PETSc version
# pkg-config found. Every output file and --version carry them (src/io/schema.cpp).
#
# The commit is read at every build, not only at configure time: a binary built after a commit
# must name that commit (a long run's provenance is what its binary says). Included from
# src/CMakeLists.txt, this file defines the target segmix_version, which runs this same file in
# script mode (cmake -P) at each build; configure_file rewrites the header only when its text
# changes, so an unchanged commit recompiles nothing.
function(segmix_write_version source_dir out project_version petsc_version)
  set(SEGMIX_GIT_DESCRIBE "unknown")
  set(SEGMIX_GIT_COMMIT "unknown")
  find_package(Git QUIET)
  if(GIT_FOUND)
    execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --tags
                    WORKING_DIRECTORY ${source_dir} OUTPUT_VARIABLE describe
                    RESULT_VARIABLE describe_status OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse HEAD
                    WORKING_DIRECTORY ${source_dir} OUTPUT_VARIABLE commit
                    RESULT_VARIABLE commit_status OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(describe_status EQUAL 0 AND commit_status EQUAL 0)
      set(SEGMIX_GIT_DESCRIBE "${describe}")
      set(SEGMIX_GIT_COMMIT "${commit}")
    endif()
  endif()
  set(PROJECT_VERSION "${project_version}")
  set(PETSC_VERSION "${petsc_version}")
  configure_file(${source_dir}/cmake/version.hpp.in ${out} @ONLY)
endfunction()

if(CMAKE_SCRIPT_MODE_FILE)
  segmix_write_version("${SOURCE_DIR}" "${OUT}" "${PROJECT_VERSION}" "${PETSC_VERSION}")
else()
  set(SEGMIX_GENERATED_DIR ${PROJECT_BINARY_DIR}/generated)
  set(_segmix_version_header ${SEGMIX_GENERATED_DIR}/segmix/version.hpp)
  segmix_write_version("${PROJECT_SOURCE_DIR}" "${_segmix_version_header}" "${PROJECT_VERSION}"
                       "${PETSC_VERSION}")
  add_custom_target(segmix_version
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${_segmix_version_header}
            -DPROJECT_VERSION=${PROJECT_VERSION} -DPETSC_VERSION=${PETSC_VERSION}
            -P ${PROJECT_SOURCE_DIR}/cmake/SegmixVersion.cmake
    BYPRODUCTS ${_segmix_version_header}
    COMMENT "segmix version header (git commit)")
endif()
