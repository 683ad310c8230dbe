# foxglove_bridge across processes (127.0.0.1 only): the independent Python client (websockets +
# mcap-ros2-support), a client that stops reading, configuration errors.
if(NOT TARGET holo::testing OR NOT TARGET holo_foxglove_bridge)
  message(STATUS "tests/foxglove not built: needs shared/testing and nodes/foxglove_bridge")
  return()
endif()

# The independent client runs on the venv's Python (scripts/setup.sh: pip install websockets
# mcap-ros2-support).
holo_add_python_checked_gtest(foxglove_processes SOURCES foxglove_bridge_test.cpp
                              DEPS holo::ring holo::testing holo::msgs
                              NODE holo_foxglove_bridge PYTHON_DEFINE HOLO_FOXGLOVE_PYTHON TIMEOUT 180)
