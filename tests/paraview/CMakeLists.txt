# Real clients open segmix's outputs: ParaView (pvpython, headless) reads every XDMF/VTK file
# (label "paraview"), h5py reads the files of runs killed mid-way (label "live") and finds no
# NaN in the output of any command (label "io").
# Debian packages: paraview python3-paraview (pvpython) and python3-h5py (scripts/bootstrap.sh).
find_program(SEGMIX_PVPYTHON pvpython)
# h5py comes from Debian's python3; another python3 first on PATH (pyenv) may lack it.
find_program(SEGMIX_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)

if(SEGMIX_PVPYTHON)
  add_test(NAME paraview_opens_every_output
           COMMAND ${SEGMIX_PVPYTHON} --force-offscreen-rendering
                   ${CMAKE_CURRENT_SOURCE_DIR}/check_paraview.py $<TARGET_FILE:segmix>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/paraview_work)
  set_tests_properties(paraview_opens_every_output PROPERTIES LABELS "paraview"
                       ENVIRONMENT "QT_QPA_PLATFORM=offscreen" TIMEOUT 300)
else()
  message(WARNING "segmix: pvpython not found (Debian package paraview); the ParaView test is "
                  "not registered")
endif()

if(SEGMIX_SYSTEM_PYTHON)
  add_test(NAME live_publication_survives_sigkill
           COMMAND ${SEGMIX_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_live_publication.py
                   $<TARGET_FILE:segmix> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/live_work)
  set_tests_properties(live_publication_survives_sigkill PROPERTIES LABELS "live;io" TIMEOUT 300)
  add_test(NAME h5py_finds_no_nan_in_any_output
           COMMAND ${SEGMIX_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_no_nan.py
                   $<TARGET_FILE:segmix> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/no_nan_work)
  set_tests_properties(h5py_finds_no_nan_in_any_output PROPERTIES LABELS "io" TIMEOUT 300)
endif()
