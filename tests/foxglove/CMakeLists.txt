# foxglove_bridge across processes (127.0.0.1 only): the independent Python client (websockets +
# mcap-ros2-support), a client that stops reading, configuration errors.
if(NOT TARGET holo::testing OR NOT TARGET holo_foxglove_bridge)
  message(STATUS "tests/foxglove not built: needs shared/testing and nodes/foxglove_bridge")
  return()
endif()

# The venv comes from scripts/setup.sh (.venv/bin/pip install websockets mcap-ros2-support). A
# missing interpreter or package fails the test: an independent check that silently skips is no check.
if(NOT HOLO_PYTHON)
  set(HOLO_PYTHON "${CMAKE_SOURCE_DIR}/.venv/bin/python")
endif()
holo_add_gtest(foxglove_processes SOURCES foxglove_bridge_test.cpp DEPS holo::ring holo::testing holo::msgs
               LABEL integration TIMEOUT 180)
target_compile_definitions(test_foxglove_processes PRIVATE HOLO_FOXGLOVE_PYTHON="${HOLO_PYTHON}")
add_dependencies(test_foxglove_processes holo_foxglove_bridge)
