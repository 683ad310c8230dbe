// libFuzzer entry for the launch-file parser (build: shared/launch/fuzz/CMakeLists.txt,
// docs/launch_format.md#fuzzing).
#include "shared/launch/fuzz/fuzz_one.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    holo::launch::fuzz::fuzz_one(data, size);
    return 0;
}
