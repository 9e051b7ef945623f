# The scenario <background> end to end through `synthpipe sample`, with
# OpenCV as the camera oracle (tests/test_bgscene_opencv.py; Debian's
# python3-opencv).  The C side is tests/test_bgscene.c.
find_program(SP_BGSCENE_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME bgscene_opencv
         COMMAND ${SP_BGSCENE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_bgscene_opencv.py
                 $<TARGET_FILE:synthpipe_cli> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/bgscene_opencv)
set_tests_properties(bgscene_opencv PROPERTIES TIMEOUT 300)
