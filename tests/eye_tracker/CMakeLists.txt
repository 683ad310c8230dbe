# Eye tracking on a synthetic visitor (face crop from opencv-doc's messi5.jpg over home.jpg) and
# KCF on opencv-doc's vtest.avi. Both need Debian's opencv-doc (scripts/setup.sh installs it) and
# the cascade from opencv-data; without them the cases skip with a message.
find_path(HOLO_OPENCV_SAMPLES_DIR aloeL.jpg PATHS /usr/share/doc/opencv-doc/examples/data NO_DEFAULT_PATH)
if(TARGET holo_eye_tracker_kernels)
  holo_add_gtest(eye_tracking SOURCES eye_tracking_test.cpp synthetic_sequence.cpp
                 DEPS holo::eye_tracker_kernels LABEL integration TIMEOUT 60)
  if(TARGET test_eye_tracking)
    # The walker on the right of vtest.avi's first frame.
    target_compile_definitions(test_eye_tracking PRIVATE "HOLO_VTEST_BOX=636, 238, 52, 86"
                              )
    if(HOLO_OPENCV_SAMPLES_DIR)
      target_compile_definitions(test_eye_tracking PRIVATE HOLO_OPENCV_SAMPLES_DIR="${HOLO_OPENCV_SAMPLES_DIR}")
    endif()
  endif()
endif()
# The node as a process over rings (the test creates the segments itself, as the launcher does).
if(TARGET holo_eye_tracker AND TARGET holo::testing)
  holo_add_gtest(eye_tracker_node SOURCES eye_tracker_node_test.cpp synthetic_sequence.cpp
                 DEPS holo::eye_tracker_kernels holo::ring holo::testing LABEL integration TIMEOUT 60)
  add_dependencies(test_eye_tracker_node holo_eye_tracker)
  if(HOLO_OPENCV_SAMPLES_DIR)
    target_compile_definitions(test_eye_tracker_node PRIVATE HOLO_OPENCV_SAMPLES_DIR="${HOLO_OPENCV_SAMPLES_DIR}")
  endif()
endif()
