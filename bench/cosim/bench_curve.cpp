// Cost of curved track: the curve-insertion runs (examples/curve-insertion/) on straight track and
// on the 4000 m curve with 160 mm cross level, same catenary (22 spans), same pantograph path
// (440–880 m), same co-simulated multibody pantograph. The target: a curved-track 3-D run
// costs at most 1.5× the straight-track run of the same catenary.
//
//   ninja -C build railcosim_bench_curve && ./build/bin/railcosim_bench_curve [--repeat N]
//
// Each case runs the railcosim command line end to end (N times, default 1); the time loop is the
// run's own "performance.wall_s" from summary.json, the build is the whole command minus it
// (loading, track geometry, catenary layout and initialisation). Nothing is asserted: the figures
// depend on the machine. Note that the 4000 m / ±200 mm case loses contact often (the stiff spot
// of thesis §16.6.2), which costs contact iterations; the (+200, 0) mm case is the like-for-like
// comparison of geometry alone.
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
    const auto dir = std::filesystem::temp_directory_path() / ("railcosim-bench-curve-" + std::to_string(::getpid()));
    struct Row { const char* name; double run_s, total_s; long steps; };
    Row rows[] = {{"straight", 0, 0, 0}, {"r4000", 0, 0, 0}, {"r4000-stagger-200-0", 0, 0, 0}};
    for (Row& row : rows) {
        row.run_s = row.total_s = std::numeric_limits<double>::infinity();
        for (int k = 0; k < repeat; ++k) {
            const std::string out = (dir / row.name).string();
            const auto r = timed_run(RAILCOSIM_SOURCE_DIR "/examples/curve-insertion/" + std::string(row.name) + ".yaml", out);
            if (!r) {
                std::fprintf(stderr, "bench_curve: the run of %s failed\n", row.name);
                return 1;
            }
            const double loop = r->performance["wall_s"].get<double>();
            row.run_s = std::min(row.run_s, loop);
            row.total_s = std::min(row.total_s, r->total_s);
            row.steps = r->performance["steps"].get<long>();
            std::printf("%-20s run %d: time loop %.2f s, whole command %.2f s\n", row.name, k + 1, loop, r->total_s);
        }
    }
    std::filesystem::remove_all(dir);
    std::printf("\ncurve insertion, 440-880 m, best of %d\n", repeat);
    std::printf("%-20s %8s %12s %12s %12s %12s\n", "case", "steps", "time loop s", "us/step", "vs straight", "build s");
    for (const Row& r : rows)
        std::printf("%-20s %8ld %12.2f %12.1f %12.3f %12.2f\n", r.name, r.steps, r.run_s,
                    1e6 * r.run_s / static_cast<double>(r.steps), r.run_s / rows[0].run_s, r.total_s - r.run_s);
    std::printf("\ncurved (+200, 0) / straight, time loop: %.3f (target <= 1.5)\n", rows[2].run_s / rows[0].run_s);
    return 0;
}
