# Sequence-jump / re-initialisation detector shared by the nodes with per-stream temporal state.
holo_add_library(seq)
holo_add_gtest(seq SOURCES sequence_guard_test.cpp DEPS holo::seq LABEL unit)
