# Runs SCRIPT with HOLO_PYTHON (PY); fails (never skips) when that interpreter is missing.
# Arguments: ARGS ("|"-separated) when given, else EXE WORK VIA_RINGS (check_bag.py).
if(NOT EXISTS "${PY}")
  message(FATAL_ERROR "HOLO_PYTHON '${PY}' does not exist: run scripts/setup.sh (python3 -m venv "
                      ".venv && .venv/bin/pip install mcap mcap-ros2-support) or pass -DHOLO_PYTHON=...")
endif()
if(DEFINED ARGS)
  string(REPLACE "|" ";" ARGS "${ARGS}")
else()
  set(ARGS "${EXE}" "${WORK}" "${VIA_RINGS}")
endif()
execute_process(COMMAND "${PY}" "${SCRIPT}" ${ARGS} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  get_filename_component(name "${SCRIPT}" NAME)
  message(FATAL_ERROR "${name} failed (${rc})")
endif()
