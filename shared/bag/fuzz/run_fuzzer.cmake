# Runs the libFuzzer bag reader for SECONDS on a scratch copy of the seed corpus (new inputs go to
# WORK, never into the source tree). A crash, leak, timeout or out-of-memory fails the test and
# leaves the reproducer (crash-*, leak-*, ...) in WORK.
file(MAKE_DIRECTORY ${WORK}/corpus)
execute_process(COMMAND ${FUZZER} -max_total_time=${SECONDS} -timeout=10 -rss_limit_mb=1024
                        -max_len=65536 -print_final_stats=1 -artifact_prefix=${WORK}/
                        ${WORK}/corpus ${SEEDS}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fuzz_bag_reader failed (${rc}); reproducer in ${WORK}")
endif()
