holo_add_library(launch SOURCES model.cpp control.cpp supervisor.cpp DEPS holo::node holo::ring holo::params holo::log)
holo_add_executable(holo-launch SOURCES launch_main.cpp DEPS holo::launch)
holo_add_benchmark(launch_restart SOURCES bench_restart.cpp DEPS holo::launch holo::ring holo::msgs)
