# The evaluation's tests: the plotting script on a tiny CSV fixture (unit); the quick evaluation
# and the recorded-bag replay regression are added below once their tools are built.
find_program(HOLO_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(HOLO_SYSTEM_PYTHON)
  add_test(NAME eval_plot_fixture
           COMMAND ${HOLO_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plot_fixture_test.py
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(eval_plot_fixture PROPERTIES LABELS unit TIMEOUT 60)
endif()
