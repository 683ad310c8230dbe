# Argument parsing (CLI11) and the message printer every verb shares.
holo_add_library(cli SOURCES common/args.cpp common/message_fields.cpp DEPS CLI11::CLI11 holo::msgs fmt::fmt)
holo_add_executable(holo SOURCES holo.cpp)
holo_add_executable(holo-node SOURCES node_cli.cpp DEPS holo::launch holo::cli)
holo_add_executable(holo-param SOURCES param_cli.cpp DEPS holo::launch holo::cli)
holo_add_executable(holo-topic SOURCES topic_cli.cpp DEPS holo::launch holo::ring holo::msgs holo::cli)

# Every verb's --help: usage on stdout, exit 0 (also after a sub-verb).
if(HOLO_BUILD_TESTS)
  add_test(NAME cli.help
           COMMAND ${CMAKE_COMMAND} -DHOLO=${CMAKE_BINARY_DIR}/bin/holo
                   "-DVERBS=bag;bag record;bag play;bag info;bag recover;bag export;calibrate;eval;launch;node;node list;node info;node restart;node stop;node start;node launches;param;param list;param get;param set;scene;scene gt;scene cache;topic;topic list;topic info;topic hz;topic bw;topic echo;zed2"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_help.cmake)
  set_tests_properties(cli.help PROPERTIES LABELS unit TIMEOUT 60)
endif()

# Bash completion: the build's copy is what users source (shared/cli/README.md); cmake --install
# puts it where bash-completion finds it.
configure_file(completion/holo.bash ${CMAKE_BINARY_DIR}/share/bash-completion/completions/holo COPYONLY)
install(FILES completion/holo.bash DESTINATION share/bash-completion/completions RENAME holo)
