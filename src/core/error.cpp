#include "core/error.hpp"

#include <cstdio>
#include <cstdlib>

namespace railcosim {

std::string InputError::format(const std::string& file, int line, const std::string& key, const std::string& what) {
    std::string s = file.empty() ? std::string("<input>") : file;
    if (line > 0) s.append(":").append(std::to_string(line));
    if (!key.empty()) s.append(": ").append(key);
    return s.append(": ").append(what);
}

void invariant_failed(const char* expr, const char* file, int line, const std::string& msg) {
    std::fprintf(stderr, "railcosim: internal error (this is a bug, please report it): %s:%d: %s: %s\n",
                 file, line, expr, msg.c_str());
    std::abort();
}

}  // namespace railcosim
