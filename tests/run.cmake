# synthpipe run and merge (docs/cli.md, docs/format-dataset.md): kill -9 at
# ten moments and resume, corrupt frames, changed inputs, a failing mesh,
# shards merged.  Included by tests/CMakeLists.txt.  A small scenario
# (tests/fixtures/run/small.xml: 24 frames of 48x36 pixels at 2 spp).
find_program(SP_RUN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH
             DOC "Debian's Python 3 with OpenImageIO's module, for the run tests")
foreach(case kill resume failed shards)
  add_test(NAME run_${case}
           COMMAND ${SP_RUN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run/test_run.py
                   $<TARGET_FILE:synthpipe_cli> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/run-${case} ${case})
  set_tests_properties(run_${case} PROPERTIES TIMEOUT 600)
endforeach()
