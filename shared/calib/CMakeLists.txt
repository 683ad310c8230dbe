holo_add_library(calib SOURCES board_pose.cpp DEPS holo::core holo_opencv yaml-cpp)
# `holo calibrate` lives with the other commands (shared/cli/calibrate/).
holo_add_executable(holo-calibrate SOURCES ${CMAKE_SOURCE_DIR}/shared/cli/calibrate/holo_calibrate.cpp DEPS holo::calib holo::cli)
holo_add_gtest(calib SOURCES board_pose_test.cpp DEPS holo::calib LABEL unit TIMEOUT 60)
holo_add_gtest(calibrate_cli SOURCES calibrate_cli_test.cpp DEPS holo::calib LABEL integration TIMEOUT 60)
if(TARGET test_calibrate_cli)
  add_dependencies(test_calibrate_cli holo-calibrate)
endif()
