# Calibrated cameras (synthpipe/camera.h) and KITTI calibrations
# (synthpipe/kitti.h) against OpenCV: camera_tool evaluates synthpipe's
# functions, test_camera_opencv.py compares them with cv2.projectPoints and
# cv2.transform (Debian's python3-opencv; SP_OPENCV_PYTHON from post.cmake).
add_executable(camera_tool ${CMAKE_CURRENT_SOURCE_DIR}/camera_tool.c)
target_link_libraries(camera_tool PRIVATE synthpipe::dataset)
find_program(SP_CAMERA_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME camera_opencv
         COMMAND ${SP_CAMERA_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_camera_opencv.py
                 $<TARGET_FILE:camera_tool> ${CMAKE_CURRENT_BINARY_DIR}/camera_opencv)
set_tests_properties(camera_opencv PROPERTIES TIMEOUT 120)
