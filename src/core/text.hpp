// Small text helpers for user-facing messages.
#pragma once

#include <string>
#include <string_view>

namespace railcosim {

// User text echoed inside an error message: in double quotes, escaped, on one line, cut to 60
// characters (at a UTF-8 character boundary) so a message never spills over or shows raw bytes.
std::string quote(std::string_view text);

}  // namespace railcosim
