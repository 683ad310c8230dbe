holo_add_library(calib SOURCES board_pose.cpp DEPS holo::core holo_opencv yaml-cpp)
holo_add_executable(holo-calibrate SOURCES calibrate_main.cpp DEPS holo::calib)
holo_add_gtest(calib SOURCES board_pose_test.cpp DEPS holo::calib LABEL unit TIMEOUT 60)
