holo_add_library(eval
  SOURCES metrics.cpp io.cpp views.cpp
  DEPS holo::core holo::msgs holo_opencv OpenEXR::OpenEXR fmt::fmt)
holo_add_gtest(eval_metrics SOURCES metrics_test.cpp io_test.cpp DEPS holo::eval LABEL unit TIMEOUT 60)
