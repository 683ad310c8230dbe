holo_add_library(params SOURCES params.cpp DEPS holo::core yaml-cpp)
holo_add_gtest(params SOURCES params_test.cpp DEPS holo::params LABEL unit)
