// libFuzzer entry for the bag reader (build: shared/bag/fuzz/CMakeLists.txt, docs/bag_format.md).
#include "shared/bag/fuzz/fuzz_one.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    holo::bag::fuzz::fuzz_one(data, size);
    return 0;
}
