# Runs a libFuzzer target for SECONDS on a scratch corpus seeded from SEEDS (a ,-separated list of
# directories, read recursively; new inputs go to WORK, never into the source tree), inputs up to
# MAX_LEN bytes. A crash, leak, timeout or out-of-memory fails the test and leaves the reproducer
# (crash-*, leak-*, timeout-*, oom-*) in WORK. Called by the tests holo_fuzz.cmake registers:
#   cmake -DFUZZER=EXE -DSEEDS=a,b -DWORK=DIR -DSECONDS=N -DMAX_LEN=N -P run_fuzzer.cmake
file(MAKE_DIRECTORY ${WORK}/corpus)
string(REPLACE "," ";" SEED_DIRS "${SEEDS}")
execute_process(COMMAND ${FUZZER} -max_total_time=${SECONDS} -timeout=10 -rss_limit_mb=1024
                        -max_len=${MAX_LEN} -print_final_stats=1 -artifact_prefix=${WORK}/
                        ${WORK}/corpus ${SEED_DIRS}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${FUZZER} failed (${rc}); reproducer in ${WORK}")
endif()
