// Runs the railcosim binary for end-to-end tests: exit status, stdout and stderr.
#pragma once

#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace railcosim::test {

struct CliResult {
    int status = -1;
    std::string out, err;
};

inline std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

inline CliResult run_cli(const std::string& args) {
    // One pair of capture files per call: tests may run several commands at once (threads).
    static std::atomic<int> calls{0};
    const auto dir = std::filesystem::temp_directory_path() / ("railcosim-cli-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::string tag = std::to_string(calls++);
    const std::string out = (dir / ("stdout" + tag)).string(), err = (dir / ("stderr" + tag)).string();
    const std::string cmd = std::string(RAILCOSIM_BINARY) + " " + args + " > " + out + " 2> " + err;
    const int raw = std::system(cmd.c_str());
    CliResult r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    std::filesystem::remove(out);
    std::filesystem::remove(err);
    return r;
}

inline std::string source(const std::string& rel) { return std::string(RAILCOSIM_SOURCE_DIR) + "/" + rel; }

}  // namespace railcosim::test
