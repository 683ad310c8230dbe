# Bag tests across processes: the independent Python reader, record -> play through real rings,
# lockstep replay determinism, damaged bags through the CLI.

holo_add_executable(bag_sample SOURCES bag_sample.cpp DEPS holo::bag)
# With the runtime present, bag_sample can also record through real rings and the real recorder.
if(TARGET holo::ring AND TARGET holo::testing AND TARGET holo_bag_recorder)
  target_link_libraries(bag_sample PRIVATE holo::ring holo::testing)
  target_compile_definitions(bag_sample PRIVATE HOLO_BAG_SAMPLE_RINGS)
  add_dependencies(bag_sample holo_bag_recorder)
  set(HOLO_BAG_VIA_RINGS 1)
else()
  set(HOLO_BAG_VIA_RINGS 0)
endif()

# The venv comes from scripts/setup.sh (python3 -m venv .venv && .venv/bin/pip install mcap
# mcap-ros2-support). A missing interpreter fails the test: an independent check that silently
# skips is no check.
set(HOLO_PYTHON "${CMAKE_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH
    "Python with the PyPI packages mcap and mcap-ros2-support (tests/bag/check_bag.py)")
# A check by one of the Python scripts here (run_python_check.cmake runs it on HOLO_PYTHON):
# NAME, the script, its |-separated ARGS and the CTest TIMEOUT.
function(_holo_bag_python_check name script args timeout)
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -DPY=${HOLO_PYTHON} -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/${script} "-DARGS=${args}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_python_check.cmake)
  set_tests_properties(${name} PROPERTIES LABELS integration TIMEOUT ${timeout})
endfunction()
if(HOLO_BUILD_TESTS)
  add_test(NAME bag.python_reader
           COMMAND ${CMAKE_COMMAND} -DPY=${HOLO_PYTHON}
                   -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/check_bag.py
                   -DEXE=$<TARGET_FILE:bag_sample> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/python_reader
                   -DVIA_RINGS=${HOLO_BAG_VIA_RINGS}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_python_check.cmake)
  set_tests_properties(bag.python_reader PROPERTIES LABELS integration TIMEOUT 60)
endif()

if(TARGET holo::ring AND TARGET holo::node AND TARGET holo::testing AND TARGET holo_bag_recorder
   AND TARGET holo_bag_player)
  holo_add_node(bag_test_relay SOURCES bag_test_relay.cpp DEPS holo::node)
  holo_add_gtest(bag_integration SOURCES bag_integration_test.cpp
                 DEPS holo::bag holo::ring holo::testing LABEL integration TIMEOUT 60)
  # The test runs the real node binaries.
  add_dependencies(test_bag_integration holo_bag_recorder holo_bag_player holo_bag_test_relay holo-bag)
  # Damaged bags through `holo bag play` and `holo bag info --verify`.
  holo_add_gtest(bag_damage SOURCES bag_damage_test.cpp
                 DEPS holo::bag holo::ring holo::testing LABEL integration TIMEOUT 120)
  add_dependencies(test_bag_damage holo_bag_player holo-bag)
endif()

# ros2-profile bags (holo_bag_recorder profile ros2, `holo bag export`) read with no topic filter
# by the same Python packages (check_ros2_bag.py); needs the recorder, so only with the runtime.
if(HOLO_BUILD_TESTS AND HOLO_BAG_VIA_RINGS)
  _holo_bag_python_check(bag.ros2_reader check_ros2_bag.py
                         "$<TARGET_FILE:bag_sample>|$<TARGET_FILE:holo-bag>|${CMAKE_CURRENT_BINARY_DIR}/ros2_reader" 120)
endif()

# A real graph (camera_driver, synthetic exhibit, live) recorded by an x-holo and a ros2 recorder
# at once (ros2_graph.yaml); check_ros2_graph.py compares the two and the export of the first.
if(HOLO_BUILD_TESTS AND HOLO_BAG_VIA_RINGS AND TARGET holo_camera_driver AND TARGET holo-launch
   AND TARGET holo-topic)
  _holo_bag_python_check(bag.ros2_graph check_ros2_graph.py
                         "$<TARGET_FILE:holo-launch>|$<TARGET_FILE:holo-bag>|$<TARGET_FILE:holo-topic>|${CMAKE_SOURCE_DIR}|${CMAKE_CURRENT_BINARY_DIR}/ros2_graph"
                         300)
endif()
