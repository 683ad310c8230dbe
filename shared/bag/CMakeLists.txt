find_package(ZLIB REQUIRED)  # zlib1g-dev: crc32 for MCAP's CRCs

holo_add_library(bag
  SOURCES mcap.cpp mcap_writer.cpp mcap_reader.cpp recover.cpp ros2.cpp ros_mirror.cpp bag.cpp
  DEPS holo::core holo::msgs PkgConfig::LZ4 PkgConfig::ZSTD ZLIB::ZLIB)

holo_add_gtest(bag
  SOURCES mcap_test.cpp ros2_test.cpp recover_test.cpp
  DEPS holo::bag LABEL unit TIMEOUT 60)

# `holo bag`: record/play exec the bag_recorder/bag_player nodes built beside it.
holo_add_executable(holo-bag SOURCES holo_bag.cpp DEPS holo::bag)
