holo_add_library(msgs SOURCES msgs.cpp mask_box.cpp)
holo_add_gtest(msgs_mask_box SOURCES mask_box_test.cpp DEPS holo::msgs LABEL unit TIMEOUT 30)
