holo_add_library(synth
  SOURCES image_io.cpp renderer.cpp sensor_model.cpp rgbd_pack.cpp synthetic_camera.cpp
  DEPS holo::scene holo_opencv OpenEXR::OpenEXR)

# The `holo scene` verb needs the path tracer (a unit processed before this one).
if(TARGET holo_pathtracer)
  holo_add_executable(holo-scene SOURCES holo_scene.cpp DEPS holo::synth holo::pathtracer)
endif()
