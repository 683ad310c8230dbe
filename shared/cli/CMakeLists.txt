holo_add_executable(holo SOURCES holo.cpp)
holo_add_executable(holo-node SOURCES node_cli.cpp DEPS holo::launch)
holo_add_executable(holo-topic SOURCES topic_cli.cpp DEPS holo::launch holo::ring holo::msgs)

# Every verb's --help: usage on stdout, exit 0 (also after a sub-verb).
if(HOLO_BUILD_TESTS)
  add_test(NAME cli.help
           COMMAND ${CMAKE_COMMAND} -DHOLO=${CMAKE_BINARY_DIR}/bin/holo
                   "-DVERBS=bag;bag record;bag play;bag info;bag recover;bag export;calibrate;eval;launch;node;scene;scene gt;scene cache;topic;zed2"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_help.cmake)
  set_tests_properties(cli.help PROPERTIES LABELS unit TIMEOUT 60)
endif()
