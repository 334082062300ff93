#include "core/error.hpp"

#include <cstdio>
#include <cstdlib>

namespace railcosim {

void invariant_failed(const char* expr, const char* file, int line, const std::string& msg) {
    std::fprintf(stderr, "railcosim: internal error (this is a bug, please report it): %s:%d: %s: %s\n",
                 file, line, expr, msg.c_str());
    std::abort();
}

}  // namespace railcosim
