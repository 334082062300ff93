// libFuzzer target for the case loader (built by cmake/Sanitizers.cmake with clang++ and
// -fsanitize=fuzzer,address,undefined; see fuzz/README.md).
//
// Any input must give a Case or an InputError; any other exception escapes and aborts, which
// libFuzzer reports as a crash, as it does sanitizer reports, leaks and timeouts. Two documented
// contracts are checked as well (abort when broken):
//  * an InputError message is one line (core/error.hpp: "printed as one line");
//  * a Case that was accepted is written back by write_case to text that parse_case accepts
//    (io/case_loader.hpp).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/error.hpp"
#include "io/case_loader.hpp"

namespace {

constexpr std::size_t kMaxInput = 64 * 1024;  // the 10 MB file limit is not what is being fuzzed

[[noreturn]] void broken(const char* what, const std::string& detail) {
    std::fprintf(stderr, "railcosim fuzz: %s\n%s\n", what, detail.c_str());
    std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size > kMaxInput) return -1;  // -1: not added to the corpus
    const std::string text(reinterpret_cast<const char*>(data), size);
    railcosim::Case c;
    try {
        c = railcosim::io::parse_case(text, "fuzz.yaml");
    } catch (const railcosim::InputError& e) {  // the expected way to refuse bad input
        const std::string msg = e.what();
        if (msg.find_first_of("\r\n") != std::string::npos) broken("InputError message is not one line:", msg);
        return 0;
    }
    const std::string written = railcosim::io::write_case(c);
    try {
        (void)railcosim::io::parse_case(written, "fuzz-written.yaml");
    } catch (const railcosim::InputError& e) {
        broken("write_case output refused by parse_case:", std::string(e.what()) + "\n--- written:\n" + written);
    }
    return 0;
}
