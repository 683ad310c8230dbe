# Image kernels shared by the reflection tracer and the point-cloud merger: a small owning 2-D
# array (image.hpp) and the Kawase blur pyramids rho_gamma / rho_g of the paper's Section 3.3.
holo_add_library(image SOURCES kawase.cpp DEPS glm::glm)
add_subdirectory(tests)
holo_add_benchmark(kawase SOURCES ${CMAKE_SOURCE_DIR}/shared/bench/bench_kawase.cpp DEPS holo::image benchmark::benchmark)  # the program: shared/bench/
