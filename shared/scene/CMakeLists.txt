holo_add_library(scene
  SOURCES mesh.cpp texture.cpp yaml_reader.cpp loader.cpp exhibit.cpp ray_scene.cpp
  DEPS holo::msgs holo::material yaml-cpp assimp::assimp embree fmt::fmt glm::glm Threads::Threads)
