# Writes ${SEGMIX_GENERATED_DIR}/segmix/version.hpp at configure time: the segmix version, the
# git commit of the source tree (`git describe`, "unknown" outside a git checkout) and the
# PETSc version pkg-config found. Every output file carries them (src/io/schema.cpp).
set(SEGMIX_GIT_DESCRIBE "unknown")
set(SEGMIX_GIT_COMMIT "unknown")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --tags
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE describe
                  RESULT_VARIABLE describe_status OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse HEAD
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE commit
                  RESULT_VARIABLE commit_status OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(describe_status EQUAL 0 AND commit_status EQUAL 0)
    set(SEGMIX_GIT_DESCRIBE "${describe}")
    set(SEGMIX_GIT_COMMIT "${commit}")
  endif()
endif()
set(SEGMIX_GENERATED_DIR ${PROJECT_BINARY_DIR}/generated)
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in
               ${SEGMIX_GENERATED_DIR}/segmix/version.hpp @ONLY)
