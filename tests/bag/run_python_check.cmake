# Runs check_bag.py with HOLO_PYTHON; fails (never skips) when that interpreter is missing.
if(NOT EXISTS "${PY}")
  message(FATAL_ERROR "HOLO_PYTHON '${PY}' does not exist: run scripts/setup.sh (python3 -m venv "
                      ".venv && .venv/bin/pip install mcap mcap-ros2-support) or pass -DHOLO_PYTHON=...")
endif()
execute_process(COMMAND "${PY}" "${SCRIPT}" "${EXE}" "${WORK}" "${VIA_RINGS}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_bag.py failed (${rc})")
endif()
