# The image processing stage's lens models against OpenCV.  Included by
# tests/CMakeLists.txt.  post_tool evaluates synthpipe's models;
# test_post_opencv.py compares them with cv2.projectPoints,
# cv2.fisheye.projectPoints, cv2.undistort and cv2.fisheye.undistortImage
# (Debian's python3-opencv, installed by scripts/install-deps.sh).
find_program(SP_OPENCV_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH
             DOC "A Python 3 with numpy and OpenCV (cv2), for the post_opencv test")
execute_process(
  COMMAND ${SP_OPENCV_PYTHON} -c "import numpy, cv2; print(cv2.__version__)"
  RESULT_VARIABLE SP_OPENCV_RC OUTPUT_VARIABLE SP_OPENCV_VERSION ERROR_QUIET
  OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT SP_OPENCV_RC EQUAL 0)
  message(FATAL_ERROR "post_opencv test: ${SP_OPENCV_PYTHON} cannot import cv2 "
          "(install python3-opencv, see scripts/install-deps.sh, or set SP_OPENCV_PYTHON)")
endif()
message(STATUS "post_opencv test: ${SP_OPENCV_PYTHON}, OpenCV ${SP_OPENCV_VERSION}")

add_executable(post_tool ${CMAKE_CURRENT_SOURCE_DIR}/post_tool.c)
target_include_directories(post_tool PRIVATE ${PROJECT_SOURCE_DIR}/native/src)
target_link_libraries(post_tool PRIVATE synthpipe)
add_test(NAME post_opencv
         COMMAND ${SP_OPENCV_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_post_opencv.py
                 $<TARGET_FILE:post_tool>)
set_tests_properties(post_opencv PROPERTIES TIMEOUT 900)

# synthpipe render with <post>: labels follow the geometry, the EXR stays the
# linear pinhole render, ablations keep everything else, any thread count.
add_test(NAME post_render
         COMMAND ${SP_OPENCV_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_post_render.py
                 $<TARGET_FILE:synthpipe_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/post_render)
set_tests_properties(post_render PROPERTIES TIMEOUT 600)

# synthpipe post: frames re-processed from their EXRs equal direct renders
# byte for byte; bad input refused.
add_test(NAME post_cmd
         COMMAND ${SP_OPENCV_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_post_cmd.py
                 $<TARGET_FILE:synthpipe_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/post_cmd)
set_tests_properties(post_cmd PROPERTIES TIMEOUT 600)

# synthpipe post-fit: noise, blur and JPEG quality recovered within 10 % from
# charts made by the stage itself (post_tool chart), JPEGs of OpenImageIO,
# OpenCV and synthpipe post.
add_test(NAME post_fit
         COMMAND ${SP_OPENCV_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_post_fit.py
                 $<TARGET_FILE:synthpipe_cli> $<TARGET_FILE:post_tool> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/post_fit)
set_tests_properties(post_fit PROPERTIES TIMEOUT 900)
