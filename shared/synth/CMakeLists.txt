holo_add_library(synth
  SOURCES image_io.cpp renderer.cpp sensor_model.cpp rgbd_pack.cpp synthetic_camera.cpp raw_frame.cpp coverage.cpp
          frame_cache.cpp truth_frames.cpp
  DEPS holo::core holo::scene holo_opencv OpenEXR::OpenEXR PNG::PNG)

# The `holo scene` verb (shared/cli/scene/) needs the path tracer (a unit processed before this one); MCAP output
# comes with shared/bag when it is part of the build.
if(TARGET holo_pathtracer)
  holo_add_executable(holo-scene SOURCES ${CMAKE_SOURCE_DIR}/shared/cli/scene/holo_scene.cpp DEPS holo::synth holo::pathtracer holo::cli)
  if(TARGET holo_bag)
    target_link_libraries(holo-scene PRIVATE holo::bag)
    target_compile_definitions(holo-scene PRIVATE HOLO_HAVE_BAG=1)
  endif()
endif()
if(TARGET holo_pathtracer)
  holo_add_benchmark(scene SOURCES ${CMAKE_SOURCE_DIR}/shared/bench/bench_scene.cpp DEPS holo::synth holo::pathtracer)
endif()
