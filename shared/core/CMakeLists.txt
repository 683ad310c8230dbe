holo_add_library(core SOURCES atomic_file.cpp strings.cpp DEPS fmt::fmt Threads::Threads)
holo_add_gtest(core SOURCES atomic_file_test.cpp strings_test.cpp DEPS holo::core LABEL unit TIMEOUT 60)
