holo_add_gtest(image_kawase SOURCES kawase_test.cpp DEPS holo::image LABEL unit TIMEOUT 60)
