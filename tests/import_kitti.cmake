# synthpipe import-kitti: a small KITTI-like folder (PNGs written with
# OpenCV, frame 000000's published calibration) becomes backgrounds that
# `synthpipe check` accepts; bad folders are refused as file:line with the
# database unchanged; importing again changes nothing.
find_program(SP_IMPORT_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME import_kitti
         COMMAND ${SP_IMPORT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_import_kitti.py
                 $<TARGET_FILE:synthpipe_cli> ${CMAKE_CURRENT_BINARY_DIR}/import_kitti)
set_tests_properties(import_kitti PROPERTIES TIMEOUT 120)
