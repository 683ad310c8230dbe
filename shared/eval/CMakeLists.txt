holo_add_library(eval
  SOURCES metrics.cpp io.cpp views.cpp logged_run.cpp progress.cpp variants.cpp front_export.cpp
  DEPS holo::core holo::msgs holo_opencv OpenEXR::OpenEXR fmt::fmt yaml-cpp)
holo_add_gtest(eval_metrics SOURCES metrics_test.cpp io_test.cpp front_export_test.cpp DEPS holo::eval LABEL unit TIMEOUT 60)

# The `holo eval` driver needs the runtime (rings, params) and the ground-truth path tracer, units
# configured after this one (alphabetical order): decide once every unit has been added.
set_property(GLOBAL PROPERTY HOLO_EVAL_DIR ${CMAKE_CURRENT_SOURCE_DIR})
function(_holo_eval_driver)
  get_property(dir GLOBAL PROPERTY HOLO_EVAL_DIR)
  if(TARGET holo_ring AND TARGET holo_params AND TARGET holo_pathtracer AND TARGET holo_scene AND TARGET holo_synth)
    holo_add_library(eval_driver SOURCES ${dir}/config.cpp ${dir}/report.cpp ${dir}/budget.cpp ${dir}/graph_runner.cpp
      ${dir}/stability.cpp ${dir}/ground_truth.cpp DEPS holo::eval holo::ring holo::params holo::scene holo::synth)
    holo_add_gtest(eval_driver SOURCES ${dir}/driver_test.cpp DEPS holo::eval_driver LABEL unit TIMEOUT 60)
    # The command itself lives with the other commands (shared/cli/eval/); it drives this library.
    holo_add_executable(holo-eval SOURCES ${CMAKE_SOURCE_DIR}/shared/cli/eval/holo_eval.cpp
      DEPS holo::eval_driver holo::pathtracer holo::scene holo::cli)
  else()
    message(STATUS "holo-eval not built: needs the units shared/ring, shared/params, shared/scene, shared/synth, shared/pathtracer")
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL _holo_eval_driver)
