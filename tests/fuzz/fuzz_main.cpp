// libFuzzer entry point of one target; CONIFER_FUZZ_ENTRY names its function in
// fuzz_targets.hpp (set per executable by tests/fuzz/CMakeLists.txt).
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    conifer::fuzz::CONIFER_FUZZ_ENTRY(data, size);
    return 0;
}
