# The dataset report and the training loaders (docs/report.md,
# docs/training.md).  Included by tests/CMakeLists.txt; registered only when
# the native module is built (not in sanitizer builds): the report draws the
# scenario's distributions through it.
#
#   report_dataset    tests/report/make_dataset.py: the first 16 samples of
#                     the bundled default at 2 spp, as a `synthpipe run`
#                     dataset (build/tests/report/run) and as a `synthpipe
#                     render` folder (build/tests/report/render): the fixture
#                     of the others
#   report_page       tests/report/test_report.py: `synthpipe report` on both,
#                     the run's page opened in headless Chromium (Debian
#                     chromium), DOM ids and the screenshot's plot areas checked
#   training_loaders  tests/training/test_loaders.py: synthpipe.torch on both
#                     against the files (boxes, masks, depth, pictures),
#                     `synthpipe yolo` labels back to the boxes
#   train_detector    examples/train_detector.py: a tiny Faster R-CNN trained
#                     for 12 iterations on the run dataset (finite losses, the
#                     loss going down, detections of the right form)
if(NOT TARGET synthpipe_python)
  return()
endif()
find_program(SP_CHROMIUM NAMES chromium chromium-browser)
if(NOT SP_CHROMIUM)
  message(FATAL_ERROR "report_page test: chromium was not found (scripts/install-deps.sh installs "
          "Debian's chromium)")
endif()
set(sp_report_work ${CMAKE_CURRENT_BINARY_DIR}/report)
set(sp_report_env
    "SYNTHPIPE_CLI=$<TARGET_FILE:synthpipe_cli>;SYNTHPIPE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "SP_REPORT_DATA=${sp_report_work};CHROMIUM=${SP_CHROMIUM}"
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
add_test(NAME report_dataset
         COMMAND ${SP_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/report/make_dataset.py
                 $<TARGET_FILE:synthpipe_cli> ${PROJECT_SOURCE_DIR} ${sp_report_work})
set_tests_properties(report_dataset PROPERTIES FIXTURES_SETUP sp_report_dataset TIMEOUT 600
                     LABELS python)
add_test(NAME report_page
         COMMAND ${SP_PYTHON_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/report
                 -p test_report.py -v)
set_tests_properties(report_page PROPERTIES FIXTURES_REQUIRED sp_report_dataset TIMEOUT 900
                     LABELS python
                     ENVIRONMENT "${sp_report_env};SP_REPORT_WORK=${sp_report_work}/page")
add_test(NAME training_loaders
         COMMAND ${SP_PYTHON_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/training
                 -p test_loaders.py -v)
set_tests_properties(training_loaders PROPERTIES FIXTURES_REQUIRED sp_report_dataset TIMEOUT 600
                     LABELS python
                     ENVIRONMENT "${sp_report_env};SP_REPORT_WORK=${sp_report_work}/loaders")
add_test(NAME train_detector
         COMMAND ${SP_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/train_detector.py
                 ${sp_report_work}/run --iterations 12 --check-decrease --threads 2)
set_tests_properties(train_detector PROPERTIES FIXTURES_REQUIRED sp_report_dataset TIMEOUT 900
                     LABELS python ENVIRONMENT "${sp_report_env}")
