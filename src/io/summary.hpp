// summary.json (schema "railcosim.summary/1"): the run's statistics, read by other tools.
// Keys are fixed by the format (see docs/user-guide.md, "Outputs"); extra keys may be added, never removed.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/records.hpp"
#include "post/en50367.hpp"
#include "post/statistics.hpp"

namespace railcosim::io {

// One contact wire's share of a pantograph's contact, over the analysis window (raw force).
struct WireSummary {
    std::string name;
    double contact_time_percent = 0.0;  // share of the window's samples with this wire in contact
    double max_N = 0.0, mean_N = 0.0;   // of its raw contact force over the window's samples
};

struct PantographSummary {
    std::string name;
    double window_from_m = 0.0, window_to_m = 0.0;
    bool window_partial = false;  // the pantograph covered only [covered_from, covered_to] of the window
    double window_covered_from_m = 0.0, window_covered_to_m = 0.0;
    post::ContactForceStatistics stats{};
    double max_uplift_at_support_m = 0.0;
    double max_uplift_support_s_m = 0.0;
    post::En50367Assessment en50367;
    std::vector<WireSummary> wires;  // "wires": only when the catenary has more than one contact wire
};

struct PerformanceSummary {
    double wall_s = 0.0, simulated_s = 0.0;
    long steps = 0, solves = 0;
    int dofs = 0;
    double initialisation_s = 0.0;
    double time_step_s = 0.0;
    long unconverged_steps = 0;
    int max_iterations_used = 0;
    double peak_rss_MB = 0.0;  // the process's peak resident memory at the run's end (getrusage); 0 = not measured
};

// "realtime": only for a run paced to the wall clock (`railcosim run --realtime`): its steps, those
// that ended after their deadline (t_sim of wall time after the first step's start), the largest
// lateness, and the paced loop's wall time over the simulated time (≥ 1 when paced).
struct RealtimeSummary {
    long steps = 0, late_steps = 0;
    double max_lateness_s = 0.0;
    double real_time_factor = 0.0;
};

// "modal": only for a run with simulation.solver: modal, the solver as it ran (docs/results-format.md).
struct ModalSummary {
    int modes = 0;
    double highest_hz = 0.0;          // the highest retained mode's frequency
    double cutoff_hz = 0.0;
    std::string cutoff_source;        // "case" (simulation.modal_cutoff) or "rule" (the default rule)
    double basis_cutoff_hz = 0.0;     // the modes obtained up to it (above cutoff_hz: a shared basis, truncated)
    // The default rule's terms (docs/modal-solver.md, "Default cut-off"), whichever set the cut-off.
    double rule_cutoff_hz = 0.0, rule_filter_term_hz = 0.0, rule_doppler_hz = 0.0, rule_floor_hz = 0.0;
    bool rule_dropper_applied = false;
    double rule_dropper_f_min_hz = 0.0, rule_dropper_f_max_hz = 0.0;
    double rule_dropper_k_min_N_per_m = 0.0, rule_dropper_k_max_N_per_m = 0.0;
    long rule_droppers = 0;
    std::string source;               // "cache" or "computed"
    std::string cache_file;           // "" without a cache directory
    std::string cache_key;            // 16 hex digits (the hash of K, M and the mode options)
    std::string cache_rejected;       // why an existing cache file was not used ("" if none)
    double compute_wall_s = 0.0, compute_cpu_s = 0.0;  // computing the modes (0 when read from the cache)
    double obtain_wall_s = 0.0, obtain_cpu_s = 0.0;    // the cache read, or the computation and storing
    double setup_wall_s = 0.0, setup_cpu_s = 0.0;      // the stepper's set-up
    int windows = 0, fallback_windows = 0, threads = 0;
    long operations = 0;
    double basis_MB = 0.0;            // Φ and ω held for the run
    long residual_columns = 0, residual_solves = 0;  // load columns, and their solves with K
};

// A warning of the run: printed on standard error when it arises (also with -q) and kept in
// summary.json ("warnings": [{"code", "message"}]) for batch users.
struct Warning {
    std::string code;     // stable, e.g. "window_start_transient" (docs/user-guide.md, "Warnings")
    std::string message;  // the text printed after "railcosim: warning: "
};

struct Summary {
    std::string case_name, case_file, case_sha256, version, filter;
    std::string commit;  // git commit of the build, "<hex>[-dirty]" or "unknown" (app/build_info.hpp)
    double speed_kmh = 0.0;
    bool en50318_reference_case = false;  // an EN 50318 reference case (app::is_en50318_reference_case)
    bool complete = false;
    std::string stop_reason;
    std::vector<PantographSummary> pantographs;
    PerformanceSummary performance;
    std::optional<RealtimeSummary> realtime;  // "realtime": only with --realtime
    std::optional<ModalSummary> modal;        // "modal": only with simulation.solver: modal
    double init_max_deviation_m = 0.0;
    std::vector<ContactEvent> events;  // "events": omitted when there are none
    std::vector<Warning> warnings;     // "warnings": always present, [] when none
    std::vector<std::string> overrides;  // "overrides": the --set KEY=VALUE of the run, [] when none
};

// The keys every summary.json has, whatever ran (the pantograph and the vehicle summaries): which
// case, which build, whether it completed, its --set overrides and its warnings. S is Summary or
// VehicleSummary (the same member names).
template <class S>
void put_run_provenance(nlohmann::json& j, const S& s) {
    j["case"] = s.case_name;
    j["case_file"] = s.case_file;
    j["case_sha256"] = s.case_sha256;
    j["overrides"] = s.overrides;
    j["railcosim_version"] = s.version;
    j["railcosim_commit"] = s.commit;
    j["complete"] = s.complete;
    if (!s.stop_reason.empty()) j["stop_reason"] = s.stop_reason;
    j["warnings"] = nlohmann::json::array();
    for (const Warning& w : s.warnings) j["warnings"].push_back({{"code", w.code}, {"message", w.message}});
}

nlohmann::json to_json(const Summary& s);
void write_summary(const std::string& path, const Summary& s);

}  // namespace railcosim::io
