# What `cmake --install` ships besides the libraries and the executable: the licence, the docs,
# the shipped cases and the man pages (generated from --help, so they cannot drift from it).
#   share/doc/segmix/      LICENSE, README.md, docs/*.md, docs/figures/
#   share/segmix/cases/    cases/ (each case with its expected summary)
#   share/man/man1/        segmix.1 and segmix-<subcommand>.1 (when help2man is installed)
install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}
        FILES_MATCHING PATTERN "*.md" PATTERN "*.png" PATTERN "*.svg")
# The regeneration scripts need a build tree; the cases and their expected summaries do not.
install(DIRECTORY cases/ DESTINATION ${CMAKE_INSTALL_DATADIR}/segmix/cases
        FILES_MATCHING PATTERN "*.toml" PATTERN "*.json" PATTERN "*.csv" PATTERN "*.h5")

find_program(SEGMIX_HELP2MAN help2man)
if(SEGMIX_HELP2MAN)
  set(_segmix_man_dir ${CMAKE_BINARY_DIR}/man)
  add_custom_command(
    OUTPUT ${_segmix_man_dir}/segmix.1
    COMMAND ${CMAKE_COMMAND} -E env HELP2MAN=${SEGMIX_HELP2MAN} bash
            ${PROJECT_SOURCE_DIR}/scripts/gen_man.sh $<TARGET_FILE:segmix> ${_segmix_man_dir}
            ${PROJECT_VERSION} ${CMAKE_INSTALL_FULL_DOCDIR} ${CMAKE_INSTALL_FULL_DATADIR}/segmix/cases
    DEPENDS segmix ${PROJECT_SOURCE_DIR}/scripts/gen_man.sh
    COMMENT "help2man: man pages from segmix --help"
    VERBATIM)
  add_custom_target(segmix_man ALL DEPENDS ${_segmix_man_dir}/segmix.1)
  install(DIRECTORY ${_segmix_man_dir}/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1
          FILES_MATCHING PATTERN "*.1")
else()
  message(STATUS "segmix: help2man not found; no man pages (Debian package help2man)")
endif()
