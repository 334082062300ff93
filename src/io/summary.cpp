#include "io/summary.hpp"

#include "io/atomic_file.hpp"

namespace railcosim::io {

nlohmann::json to_json(const Summary& s) {
    using nlohmann::json;
    json j;
    j["schema"] = "railcosim.summary/1";
    put_run_provenance(j, s);
    j["speed_kmh"] = s.speed_kmh;
    j["en50318_reference_case"] = s.en50318_reference_case;
    j["filter"] = s.filter;
    j["initialisation_max_deviation_m"] = s.init_max_deviation_m;
    j["pantographs"] = json::array();
    for (const PantographSummary& p : s.pantographs) {
        json criteria = json::array();
        for (const auto& c : p.en50367.criteria)
            criteria.push_back({{"quantity", c.quantity}, {"rule", c.rule}, {"value", c.value}, {"limit", c.limit},
                                {"pass", c.pass}});
        // No sample in the window (never reached, or a window shorter than a step): the statistics
        // do not exist, and are written as null rather than as zeros that look like results.
        const bool assessed = p.stats.samples > 0;
        auto stat = [assessed](double v) { return assessed ? json(v) : json(nullptr); };
        json entry = {
            {"name", p.name},
            {"window_m", {p.window_from_m, p.window_to_m}},
            {"window_partial", p.window_partial},
            {"window_covered_m", p.window_partial ? nlohmann::json::array({p.window_covered_from_m, p.window_covered_to_m})
                                                  : nlohmann::json::array({p.window_from_m, p.window_to_m})},
            {"samples", p.stats.samples},
            {"mean_N", stat(p.stats.mean_N)},
            {"std_N", stat(p.stats.std_N)},
            {"stat_max_N", stat(p.stats.stat_max_N)},
            {"stat_min_N", stat(p.stats.stat_min_N)},
            {"max_N", stat(p.stats.max_N)},
            {"min_N", stat(p.stats.min_N)},
            {"loss_of_contact_percent", stat(p.stats.loss_of_contact_percent)},
            {"max_uplift_at_support_m", p.max_uplift_at_support_m},
            {"max_uplift_support_position_m", p.max_uplift_support_s_m},
            {"en50367",
             {{"mean_target_N", p.en50367.mean_target_N},
              {"mean_lower_N", p.en50367.mean_lower_N ? json(*p.en50367.mean_lower_N) : json(nullptr)},
              {"verdict", post::to_string(p.en50367.verdict)},
              {"pass", p.en50367.pass},
              {"criteria", criteria}}},
        };
        if (p.en50367.verdict == post::Verdict::NotAssessed)
            entry["en50367"]["not_assessed_reason"] = p.en50367.not_assessed;
        if (!p.wires.empty()) {
            entry["wires"] = json::array();
            for (const WireSummary& w : p.wires)
                entry["wires"].push_back({{"name", w.name},
                                          {"contact_time_percent", w.contact_time_percent},
                                          {"max_N", w.max_N},
                                          {"mean_N", w.mean_N}});
        }
        j["pantographs"].push_back(std::move(entry));
    }
    if (!s.events.empty()) {
        j["events"] = json::array();
        for (const ContactEvent& e : s.events)  // a NaN lateral_m (unknown) is written as null
            j["events"].push_back({{"kind", e.kind},
                                   {"pantograph", e.pantograph},
                                   {"wire", e.wire},
                                   {"time_s", e.time_s},
                                   {"position_m", e.position_m},
                                   {"lateral_m", e.lateral_m}});
    }
    const PerformanceSummary& f = s.performance;
    j["performance"] = {{"wall_s", f.wall_s},
                        {"simulated_s", f.simulated_s},
                        {"steps", f.steps},
                        {"solves", f.solves},
                        {"dofs", f.dofs},
                        {"time_step_s", f.time_step_s},
                        {"real_time_factor", f.simulated_s > 0.0 ? f.wall_s / f.simulated_s : 0.0},
                        {"initialisation_s", f.initialisation_s},
                        {"unconverged_steps", f.unconverged_steps},
                        {"max_iterations_used", f.max_iterations_used}};
    if (f.peak_rss_MB > 0.0) j["performance"]["peak_rss_MB"] = f.peak_rss_MB;
    if (s.realtime)
        j["realtime"] = {{"steps", s.realtime->steps},
                         {"late_steps", s.realtime->late_steps},
                         {"max_lateness_s", s.realtime->max_lateness_s},
                         {"real_time_factor", s.realtime->real_time_factor}};
    if (s.modal) {
        const ModalSummary& m = *s.modal;
        json rule = {{"cutoff_hz", m.rule_cutoff_hz},
                     {"filter_term_hz", m.rule_filter_term_hz},
                     {"doppler_hz", m.rule_doppler_hz},
                     {"floor_hz", m.rule_floor_hz},
                     {"dropper_term_applied", m.rule_dropper_applied},
                     {"dropper_f_max_hz", m.rule_dropper_f_max_hz},
                     {"dropper_f_min_hz", m.rule_dropper_f_min_hz},
                     {"dropper_k_max_N_per_m", m.rule_dropper_k_max_N_per_m},
                     {"dropper_k_min_N_per_m", m.rule_dropper_k_min_N_per_m},
                     {"droppers", m.rule_droppers}};
        j["modal"] = {{"modes", m.modes},
                      {"highest_hz", m.highest_hz},
                      {"cutoff_hz", m.cutoff_hz},
                      {"cutoff_source", m.cutoff_source},
                      {"basis_cutoff_hz", m.basis_cutoff_hz},
                      {"rule", rule},
                      {"source", m.source},
                      {"cache_file", m.cache_file},
                      {"cache_key", m.cache_key},
                      {"cache_rejected", m.cache_rejected},
                      {"compute_wall_s", m.compute_wall_s},
                      {"compute_cpu_s", m.compute_cpu_s},
                      {"obtain_wall_s", m.obtain_wall_s},
                      {"obtain_cpu_s", m.obtain_cpu_s},
                      {"setup_wall_s", m.setup_wall_s},
                      {"setup_cpu_s", m.setup_cpu_s},
                      {"windows", m.windows},
                      {"fallback_windows", m.fallback_windows},
                      {"threads", m.threads},
                      {"operations", m.operations},
                      {"basis_MB", m.basis_MB},
                      {"residual_columns", m.residual_columns},
                      {"residual_solves", m.residual_solves}};
    }
    return j;
}

void write_summary(const std::string& path, const Summary& s) { write_file_atomic(path, to_json(s).dump(2) + "\n"); }

}  // namespace railcosim::io
