# The suite's own rule, "a skip is not a pass", tested end to end: a tiny project built with this
# tree's holo_add_gtest (shared/cmake/holo_functions.cmake), run through scripts/test.sh. Its suite
# set-up fails, a helper's EXPECT fails, one case skips cleanly and one passes; check_rules.cmake
# asserts that CTest reports the first two as failed (not skipped), that the clean skip is a skip,
# and that scripts/test.sh exits non-zero naming the skip.
if(HOLO_BUILD_TESTS)
  add_test(NAME suite_rules.skip_is_not_a_pass
           COMMAND ${CMAKE_COMMAND} -DHOLO_ROOT=${CMAKE_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work
                   -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_rules.cmake)
  set_tests_properties(suite_rules.skip_is_not_a_pass PROPERTIES LABELS unit TIMEOUT 300)
endif()
