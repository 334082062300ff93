// One end-to-end run of the railcosim command line for the command-line benchmarks
// (bench_cosim.cpp, bench_curve.cpp): the whole command's wall time and the run's own figures
// from its summary.json ("performance": wall_s is the time loop with the static start).
#pragma once

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

struct TimedRun {
    double total_s = 0.0;  // the whole command: loading, catenary build, run, outputs
    nlohmann::json performance;
};

// `args` follow "railcosim run"; the output goes to out_dir. Empty on a failed command.
inline std::optional<TimedRun> timed_run(const std::string& args, const std::string& out_dir) {
    const std::string cmd = std::string(RAILCOSIM_BINARY) + " run " + args + " -q --no-report -o " + out_dir + " > /dev/null";
    const auto t0 = std::chrono::steady_clock::now();
    if (std::system(cmd.c_str()) != 0) return std::nullopt;
    TimedRun r;
    r.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::ifstream f(out_dir + "/summary.json");
    r.performance = nlohmann::json::parse(f)["performance"];
    return r;
}
