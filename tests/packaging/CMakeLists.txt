# Packaging tests (label "packaging"): the installed tree and the man pages.
add_test(NAME Packaging.Install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh
                                        ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(Packaging.Install PROPERTIES LABELS "packaging")
if(SEGMIX_HELP2MAN)
  add_test(NAME Packaging.ManPages COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_man_pages.sh
                                           $<TARGET_FILE:segmix> ${CMAKE_BINARY_DIR}/man)
  set_tests_properties(Packaging.ManPages PROPERTIES LABELS "packaging")
endif()
