// Co-simulation overhead on the EN 50318 300 km/h reference case (examples/en50318/300kmh.yaml):
// the same run with the pantograph solved with the catenary (--cosim none), on the multibody
// engine in this process (in-process) and in a second process through shared memory (processes).
//
//   ninja -C build railcosim_bench_cosim && ./build/bin/railcosim_bench_cosim [--repeat N]
//
// Each mode runs the railcosim command line end to end (N times, default 1) and reads the run's
// own wall time from summary.json ("performance.wall_s": the time loop with the static start, not
// the catenary build). The table gives the best of N per mode and the ratios; the target
// is processes / in-process <= 1.2. Nothing is asserted: the figures depend on the machine, and
// on a 2-core machine the two processes of the two-process run need both cores.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>

#include "timed_run.hpp"

int main(int argc, char** argv) {
    int repeat = 1;
    for (int i = 1; i + 1 < argc; ++i)
        if (std::string(argv[i]) == "--repeat") repeat = std::max(1, std::atoi(argv[i + 1]));
    const std::string kase = RAILCOSIM_SOURCE_DIR "/examples/en50318/300kmh.yaml";
    const auto dir = std::filesystem::temp_directory_path() / ("railcosim-bench-cosim-" + std::to_string(::getpid()));
    struct Row { const char* mode; double run_s, total_s; long steps; double simulated_s; };
    Row rows[] = {{"none", 0, 0, 0, 0}, {"in-process", 0, 0, 0, 0}, {"processes", 0, 0, 0, 0}};
    for (Row& row : rows) {
        row.run_s = row.total_s = std::numeric_limits<double>::infinity();
        for (int k = 0; k < repeat; ++k) {
            const std::string out = (dir / row.mode).string();
            const auto r = timed_run(kase + " --cosim " + row.mode, out);
            if (!r) {
                std::fprintf(stderr, "bench_cosim: the run with --cosim %s failed\n", row.mode);
                return 1;
            }
            const double loop = r->performance["wall_s"].get<double>();
            row.run_s = std::min(row.run_s, loop);
            row.total_s = std::min(row.total_s, r->total_s);
            row.steps = r->performance["steps"].get<long>();
            row.simulated_s = r->performance["simulated_s"].get<double>();
            std::printf("%-11s run %d: time loop %.2f s, whole command %.2f s\n", row.mode, k + 1, loop, r->total_s);
        }
    }
    std::filesystem::remove_all(dir);
    std::printf("\nEN 50318 300 km/h, %ld steps, %.2f s simulated, best of %d\n", rows[0].steps, rows[0].simulated_s, repeat);
    std::printf("%-11s %12s %14s %12s %14s\n", "mode", "time loop s", "us per step", "vs none", "whole cmd s");
    for (const Row& r : rows)
        std::printf("%-11s %12.2f %14.1f %12.3f %14.2f\n", r.mode, r.run_s, 1e6 * r.run_s / static_cast<double>(r.steps),
                    r.run_s / rows[0].run_s, r.total_s);
    std::printf("\ntwo-process / in-process wall time (time loop): %.3f (target <= 1.2)\n", rows[2].run_s / rows[1].run_s);
    std::printf("MB side cost per step (in-process − none): %.1f us\n",
                1e6 * (rows[1].run_s - rows[0].run_s) / static_cast<double>(rows[0].steps));
    return 0;
}
