// Output files are written to a temporary name in the same directory and renamed when complete,
// so an interrupted or failed run never leaves a file that looks finished.
#pragma once

#include <string>

namespace railcosim::io {

// Writes `content` to `path` atomically (write to "path.tmp-<pid>", fsync, rename). Throws
// std::runtime_error naming the path if the directory cannot be written.
void write_file_atomic(const std::string& path, const std::string& content);

// Creates the output directory (and parents) if needed and checks it is writable; throws
// std::runtime_error with the reason otherwise.
void ensure_output_directory(const std::string& dir);

}  // namespace railcosim::io
