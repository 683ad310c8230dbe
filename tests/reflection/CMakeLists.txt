# Cross-node tests of the reflection back end. They run real binaries of this build. holo_eval_driver
# is defined by a deferred call of shared/eval; a deferred call here runs after it.
set_property(GLOBAL PROPERTY HOLO_REFLECTION_TESTS_DIR ${CMAKE_CURRENT_SOURCE_DIR})
function(_holo_reflection_tests)
  get_property(dir GLOBAL PROPERTY HOLO_REFLECTION_TESTS_DIR)
  if(TARGET holo_eval_driver)
    holo_add_gtest(reflection_graph SOURCES ${dir}/reflection_graph_test.cpp DEPS holo::eval_driver
                   LABEL integration TIMEOUT 600)
  endif()
  if(TARGET holo_rt_setup AND TARGET holo_merger_kernel AND TARGET holo_pathtracer AND TARGET holo_eval)
    holo_add_gtest(reflection_ideal SOURCES ${dir}/reflection_ideal_test.cpp
                   DEPS holo::rt_setup holo::merger_kernel holo::pathtracer holo::eval LABEL integration TIMEOUT 300)
  endif()
  # The front end replayed in one process, stage by stage against the exact inputs (not a test: a
  # diagnosis tool, docs/perf/reflection.md section 4).
  if(TARGET holo_rt_setup AND TARGET holo_merger_kernel AND TARGET holo_eval_driver
     AND TARGET holo_background_subtractor_kernel AND TARGET holo_temporal_depth_filter_kernel)
    holo_add_benchmark(reflection_ablation SOURCES ${dir}/reflection_ablation.cpp
      DEPS holo::rt_setup holo::merger_kernel holo::eval_driver holo::synth holo::background_subtractor_kernel
           holo::temporal_depth_filter_kernel fmt::fmt)
  endif()
  find_package(X11 QUIET)
  if(TARGET holo_compositor AND TARGET holo_ring AND X11_FOUND)
    holo_add_gtest(compositor_window SOURCES ${dir}/compositor_window_test.cpp
                   DEPS holo::ring holo::msgs holo_opencv X11::X11 LABEL integration TIMEOUT 120)
  endif()
  if(NOT TARGET holo_eval_driver)
    message(STATUS "tests/reflection: reflection_graph needs holo_eval_driver (shared/eval + runtime units)")
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL _holo_reflection_tests)
