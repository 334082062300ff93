// libFuzzer target for the case loader (built by cmake/Sanitizers.cmake with clang++ and
// -fsanitize=fuzzer,address,undefined; see fuzz/README.md).
//
// Any input must give a Case or an InputError. Any other exception escapes and aborts, which
// libFuzzer reports as a crash, as it does sanitizer reports, leaks and timeouts.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "io/case_loader.hpp"

namespace {
constexpr std::size_t kMaxInput = 64 * 1024;  // the 10 MB file limit is not what is being fuzzed
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size > kMaxInput) return -1;  // -1: not added to the corpus
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        (void)railcosim::io::parse_case(text, "fuzz.yaml");
    } catch (const railcosim::InputError&) {
        // the expected way to refuse bad input
    }
    return 0;
}
