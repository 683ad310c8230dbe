holo_add_gtest(scene_loader SOURCES loader_test.cpp DEPS holo::scene LABEL unit TIMEOUT 60)
