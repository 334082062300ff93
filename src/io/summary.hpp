// summary.json (schema "railcosim.summary/1"): the run's statistics, read by other tools.
// Keys are fixed by the format (see docs/user-guide.md, "Outputs"); extra keys may be added, never removed.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "post/en50367.hpp"
#include "post/statistics.hpp"

namespace railcosim::io {

struct PantographSummary {
    std::string name;
    double window_from_m = 0.0, window_to_m = 0.0;
    bool window_partial = false;  // the pantograph covered only [covered_from, covered_to] of the window
    double window_covered_from_m = 0.0, window_covered_to_m = 0.0;
    post::ContactForceStatistics stats{};
    double max_uplift_at_support_m = 0.0;
    double max_uplift_support_s_m = 0.0;
    post::En50367Assessment en50367;
};

struct PerformanceSummary {
    double wall_s = 0.0, simulated_s = 0.0;
    long steps = 0, solves = 0;
    int dofs = 0;
    double initialisation_s = 0.0;
    double time_step_s = 0.0;
    long unconverged_steps = 0;
    int max_iterations_used = 0;
};

struct Summary {
    std::string case_name, case_file, case_sha256, version, filter;
    double speed_kmh = 0.0;
    bool complete = false;
    std::string stop_reason;
    std::vector<PantographSummary> pantographs;
    PerformanceSummary performance;
    double init_max_deviation_m = 0.0;
};

nlohmann::json to_json(const Summary& s);
void write_summary(const std::string& path, const Summary& s);

}  // namespace railcosim::io
