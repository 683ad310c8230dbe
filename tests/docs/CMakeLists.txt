# The docs' generated parts stay current: the node-graph diagram in docs/architecture.md
# (docs/images/node_graph.dot, .svg) is regenerated from launch/synthetic.yaml through holo-launch
# --check --print and each node's --describe, and the test fails when the committed one differs
# (fix: scripts/graph_diagram.sh, then commit docs/images/node_graph.*).
function(_holo_docs_tests)
  set(_graph holo-launch holo_camera_driver holo_background_subtractor holo_temporal_depth_filter
      holo_point_cloud_merger holo_reflection_tracer holo_compositor)
  foreach(t ${_graph})
    if(NOT TARGET ${t})
      message(STATUS "tests/docs: docs.node_graph needs ${t}")
      return()
    endif()
  endforeach()
  find_program(HOLO_DOCS_PYTHON python3)
  if(NOT HOLO_DOCS_PYTHON)
    message(STATUS "tests/docs: docs.node_graph needs python3")
    return()
  endif()
  add_test(NAME docs.node_graph
           COMMAND ${HOLO_DOCS_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/graph_diagram.py --check
                   --bin-dir ${CMAKE_BINARY_DIR}/bin
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(docs.node_graph PROPERTIES LABELS unit TIMEOUT 60)
endfunction()
# After every unit is added, so the executables' targets exist whatever folder defines them.
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL _holo_docs_tests)
