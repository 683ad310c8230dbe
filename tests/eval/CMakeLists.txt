# The evaluation's tests: the plotting script on a tiny CSV fixture (unit); the quick evaluation
# and the recorded-bag replay regression (integration) once the pipeline they run is configured.
find_program(HOLO_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(HOLO_SYSTEM_PYTHON)
  add_test(NAME eval_plot_fixture
           COMMAND ${HOLO_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plot_fixture_test.py
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(eval_plot_fixture PROPERTIES LABELS unit TIMEOUT 60)
endif()

# Both need every executable of the graph next to holo-launch and the driver library, which
# shared/eval defines once all units are added: decide at the same point (deferred calls run in
# the order they were queued, so shared/eval's comes first).
set_property(GLOBAL PROPERTY HOLO_EVAL_TESTS_DIR ${CMAKE_CURRENT_SOURCE_DIR})
function(_holo_eval_graph_tests)
  get_property(dir GLOBAL PROPERTY HOLO_EVAL_TESTS_DIR)
  set(_holo_eval_graph holo-launch holo-scene holo_camera_driver holo_background_subtractor
      holo_temporal_depth_filter holo_point_cloud_merger holo_reflection_tracer holo_compositor)
  set(_have_graph TRUE)
  foreach(t holo_eval_driver ${_holo_eval_graph})
    if(NOT TARGET ${t})
      set(_have_graph FALSE)
    endif()
  endforeach()
  if(_have_graph)
    holo_add_gtest(eval_replay SOURCES ${dir}/replay_test.cpp DEPS holo::eval_driver yaml-cpp
                   LABEL integration TIMEOUT 600)
    add_dependencies(test_eval_replay ${_holo_eval_graph})
    # `holo eval --quick` end to end: GT, the MCPT sweep, the graph runs of ours and IBL on one
    # small exhibit and the quick stability scenario(s); fails when any stage fails, a scenario
    # does not hold, or ours loses its lead over IBL on the foreground region (holo eval exits 3;
    # measured ours / ibl 0.596 at commit 9b1d495). Output and cache stay in the build tree.
    add_test(NAME eval_quick
             COMMAND ${CMAKE_BINARY_DIR}/bin/holo-eval --quick --work ${CMAKE_BINARY_DIR}/eval_quick_test
                     --out ${CMAKE_BINARY_DIR}/eval_quick_test/results
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    set_tests_properties(eval_quick PROPERTIES LABELS integration TIMEOUT 600
                         ENVIRONMENT "HOLO_CACHE_DIR=${CMAKE_BINARY_DIR}/cache")
    # The error budget is complete (shared/eval/budget.hpp): with the tracer's stages swapped for
    # ground truth (radiance, static, psi_r), ours on living_room/vase (64 x 64 views, frame 75)
    # lands within 1.25 x the ground truth's noise floor (profile budget_check; holo eval exits 1
    # otherwise). Two graph runs and two small ground truths: about 15 s on the 2-core machine.
    add_test(NAME eval_budget_check
             COMMAND ${CMAKE_BINARY_DIR}/bin/holo-eval --profile budget_check
                     --work ${CMAKE_BINARY_DIR}/eval_budget_check --out ${CMAKE_BINARY_DIR}/eval_budget_check/results
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    set_tests_properties(eval_budget_check PROPERTIES LABELS integration TIMEOUT 300
                         ENVIRONMENT "HOLO_CACHE_DIR=${CMAKE_BINARY_DIR}/cache")
  else()
    message(STATUS "tests/eval: replay and quick-eval tests need holo-eval and the graph's executables")
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL _holo_eval_graph_tests)
