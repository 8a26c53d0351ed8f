# segmix-bench-2d: the 2D solver's benchmark (400 x 100, 0-10 s, 1 and 2 ranks, with and without
# the PETSc preconditioner). Not a test: `cmake --build build --target segmix-bench-2d`.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_custom_target(segmix-bench-2d
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bench_2d.py $<TARGET_FILE:segmix>
    DEPENDS segmix
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    USES_TERMINAL
    COMMENT "2D benchmark: 400 x 100 grid, 0-10 s, 1 and 2 MPI ranks")
endif()
