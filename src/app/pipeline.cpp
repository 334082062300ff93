#include "app/pipeline.hpp"
#include "app/cosim_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <limits>
#include <optional>
#include <sys/resource.h>

#include "core/clock.hpp"
#include "core/error.hpp"
#include "geometry/irregularities.hpp"
#include "geometry/track_factory.hpp"
#include "core/interrupt.hpp"
#include "core/progress.hpp"
#include "app/build_info.hpp"
#include "app/report.hpp"
#include "io/atomic_file.hpp"
#include "io/vtk.hpp"
#include "io/case_loader.hpp"
#include "io/case_overrides.hpp"
#include "io/csv.hpp"
#include "io/hash.hpp"
#include "io/results_h5.hpp"
#include "models/recorders.hpp"
#include "post/en50367.hpp"
#include "post/filter.hpp"
#include "post/statistics.hpp"

namespace railcosim::app {

namespace {

// The process's peak resident memory so far (getrusage ru_maxrss, kB on Linux), MB.
double peak_rss_MB() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return static_cast<double>(ru.ru_maxrss) / 1024.0;
}

// The loader checked positions against the longest span the layout rules allow; here they are
// checked against the spans as laid.
void check_positions_on_layout(const Case& c, const models::CatenaryModel& cat) {
    const double begin = cat.support_s.front(), end = cat.support_s.back(), modelled_end = cat.last_span_end_s;
    const SimulationConfig& s = c.simulation;
    auto fail = [&](const SourceRef& at, const std::string& what) {
        throw InputError(at.file, at.line, at.key, what + fmt::format(" (the layout rules laid the spans from {:.1f} m "
                                                                     "to {:.1f} m, modelled spans end at {:.1f} m)",
                                                                     begin, end, modelled_end));
    };
    if (s.start_position < begin || s.start_position >= (s.end_position != 0.0 ? end : modelled_end))
        fail(s.start_source, fmt::format("{:.1f} m is outside the catenary", s.start_position));
    if (s.end_position != 0.0 && s.end_position > end)
        fail(s.end_source, fmt::format("{:.1f} m is beyond the end of the catenary", s.end_position));
    if (c.analysis.first_span == 0 && (c.analysis.from < 0.0 || c.analysis.to > modelled_end))
        fail(c.analysis.window_source,
             fmt::format("{:.1f}–{:.1f} m is not inside the modelled spans", c.analysis.from, c.analysis.to));
}

}  // namespace

bool is_en50318_reference_case(const Case& c) {
    // The reference cases name themselves (examples/en50318/*.yaml: "EN 50318 reference case, ...").
    return c.name.rfind("EN 50318 reference case", 0) == 0;
}

Prepared prepare(const std::string& case_path, const std::vector<std::string>& overrides) {
    Prepared p;
    p.kase = io::load_case(case_path, overrides);
    try {  // errors of the builders carry lines of the case as run: re-pointed at the file (--set)
        p.track = geometry::make_track(p.kase.track);
        p.catenary = models::build_catenary(p.kase.catenary, *p.track);
        if (!p.kase.catenary.layout.rules.empty()) check_positions_on_layout(p.kase, p.catenary);
    } catch (const InputError& e) {
        io::rethrow_in_case_file(e, case_path, overrides);
    }
    return p;
}

std::pair<double, double> analysis_window(const Case& c, const models::CatenaryModel& cat) {
    const AnalysisConfig& a = c.analysis;
    if (a.first_span > 0)  // spans are counted from the first modelled one (after the entry spans)
        return {cat.support_s[static_cast<std::size_t>(cat.entry_spans + a.first_span - 1)],
                cat.support_s[static_cast<std::size_t>(cat.entry_spans + a.last_span)]};
    return {a.from, a.to};
}

std::vector<double> filtered_force(const Case& c, const models::RunResult& r, std::size_t p) {
    const auto& t = r.pantographs[p].time_s;
    // A run stopped within its first step has one sample: the low-pass of a constant is itself
    // (and no sample rate to design the filter for).
    if (t.size() < 2) return r.pantographs[p].force_N;
    return post::lowpass_zero_phase(r.pantographs[p].force_N, 1.0 / (t[1] - t[0]), c.analysis.filter_cutoff,
                                    c.analysis.filter_order);
}

namespace {

// summary.json "modal" from the run's statistics (docs/results-format.md).
io::ModalSummary modal_summary_of(const models::RunStats& st) {
    const models::ModalInfo& mi = st.modal;
    const models::ModalCutoffTerms& rule = st.modal_rule;
    io::ModalSummary m;
    m.modes = mi.modes;
    m.highest_hz = mi.highest_hz;
    m.cutoff_hz = mi.cutoff_hz;
    m.cutoff_source = st.modal_cutoff_from_case ? "case" : "rule";
    m.basis_cutoff_hz = mi.basis_cutoff_hz;
    m.rule_cutoff_hz = rule.cutoff_hz;
    m.rule_filter_term_hz = rule.filter_term_hz;
    m.rule_doppler_hz = rule.doppler_hz;
    m.rule_floor_hz = rule.floor_hz;
    m.rule_dropper_applied = rule.dropper.defined;
    m.rule_dropper_f_min_hz = rule.dropper.f_min_hz;
    m.rule_dropper_f_max_hz = rule.dropper.f_max_hz;
    m.rule_dropper_k_min_N_per_m = rule.dropper.k_min_N_per_m;
    m.rule_dropper_k_max_N_per_m = rule.dropper.k_max_N_per_m;
    m.rule_droppers = static_cast<long>(rule.dropper.droppers);
    m.source = mi.from_cache ? "cache" : "computed";
    m.cache_file = mi.cache_path;
    m.cache_key = fmt::format("{:016x}", mi.cache_key);
    m.cache_rejected = mi.cache_rejected;
    m.compute_wall_s = mi.seconds;
    m.compute_cpu_s = mi.compute_cpu_s;
    m.obtain_wall_s = mi.obtain_wall_s;
    m.obtain_cpu_s = mi.obtain_cpu_s;
    m.setup_wall_s = mi.setup_wall_s;
    m.setup_cpu_s = mi.setup_cpu_s;
    m.windows = mi.windows;
    m.fallback_windows = mi.fallback_windows;
    m.threads = mi.threads;
    m.operations = mi.operations;
    m.basis_MB = mi.basis_bytes / 1e6;
    m.residual_columns = st.influence_columns;
    m.residual_solves = st.solves;
    return m;
}

// `run -v`: the modal solver as it ran (the same numbers as summary.json "modal").
std::string modal_run_lines(const io::ModalSummary& m) {
    std::string out = fmt::format(
        "modal: {} modes below {:.1f} Hz (the {}; highest {:.3f} Hz{}), {:.0f} MB for the basis\n", m.modes, m.cutoff_hz,
        m.cutoff_source == "case" ? "case's simulation.modal_cutoff" : "default rule", m.highest_hz,
        m.basis_cutoff_hz > m.cutoff_hz ? fmt::format("; from a basis up to {:.1f} Hz", m.basis_cutoff_hz) : std::string(),
        m.basis_MB);
    out += fmt::format("modal: rule max(filter term {:.1f} Hz (Doppler {:.1f}, floor {:.1f}), {}) -> {:.0f} Hz\n",
                       m.rule_filter_term_hz, m.rule_doppler_hz, m.rule_floor_hz,
                       m.rule_dropper_applied ? fmt::format("f_d,max {:.1f} Hz", m.rule_dropper_f_max_hz)
                                              : std::string("f_d,max not applied"),
                       m.rule_cutoff_hz);
    if (m.source == "cache")
        out += fmt::format("modal: modes read from the cache {} (key {}): {:.2f} s CPU, {:.2f} s wall\n", m.cache_file,
                           m.cache_key, m.obtain_cpu_s, m.obtain_wall_s);
    else
        out += fmt::format("modal: modes computed ({} windows, {} by Spectra, {} thread(s), {} operations): {:.2f} s CPU, "
                           "{:.2f} s wall{}{}\n",
                           m.windows, m.fallback_windows, m.threads, m.operations, m.compute_cpu_s, m.compute_wall_s,
                           m.cache_file.empty() ? std::string("; no cache") : "; stored in " + m.cache_file,
                           m.cache_rejected.empty() ? std::string() : " (the file there was not used: " + m.cache_rejected + ")");
    out += fmt::format("modal: stepper set-up {:.2f} s CPU, {:.2f} s wall; {} residual columns, {} solves with K\n",
                       m.setup_cpu_s, m.setup_wall_s, m.residual_columns, m.residual_solves);
    return out;
}

}  // namespace

io::Summary assess(const Prepared& prep, const models::RunResult& r, const std::vector<std::vector<double>>& filtered) {
    const Case& c = prep.kase;
    io::Summary s;
    s.case_name = c.name;
    s.case_file = c.file;
    s.case_sha256 = io::sha256_hex(c.text);  // of the case as run (with any --set overrides)
    s.version = build_version();
    s.commit = build_commit_id();
    s.filter = post::describe_zero_phase_lowpass(c.analysis.filter_order, c.analysis.filter_cutoff);
    s.speed_kmh = c.simulation.speed * 3.6;
    s.en50318_reference_case = is_en50318_reference_case(c);
    s.complete = r.complete;
    s.stop_reason = r.stop_reason;
    s.init_max_deviation_m = std::max(prep.catenary.init.max_deviation_droppers_m, prep.catenary.init.max_deviation_supports_m);
    const auto [from, to] = analysis_window(c, prep.catenary);
    const post::Supply supply = c.analysis.supply;
    for (std::size_t p = 0; p < r.pantographs.size(); ++p) {
        const models::PantographRecord& rec = r.pantographs[p];
        io::PantographSummary ps;
        ps.name = rec.name;
        ps.window_from_m = from;
        ps.window_to_m = to;
        // A pantograph that did not cover the whole window (a trailing one, or an interrupted run)
        // is assessed on the part it covered, and says so.
        // Within one step of travel counts as covered: a run stops on or just before its end position.
        const double step = rec.position_m.size() > 1 ? std::abs(rec.position_m[1] - rec.position_m[0]) : 0.0;
        const double tol = 1e-6 + step;
        if (!rec.position_m.empty() && (rec.position_m.front() > from + tol || rec.position_m.back() < to - tol)) {
            ps.window_covered_from_m = std::max(from, rec.position_m.front());
            ps.window_covered_to_m = std::max(ps.window_covered_from_m, std::min(to, rec.position_m.back()));
            ps.window_partial = true;
        }
        const auto [i0, i1] = post::window_indices(rec.position_m, from, to);
        if (i1 > i0 + 1) {
            const std::vector<double>& filt = filtered[p];
            const std::vector<double> fw(filt.begin() + static_cast<long>(i0), filt.begin() + static_cast<long>(i1));
            const std::vector<double> rw(rec.force_N.begin() + static_cast<long>(i0), rec.force_N.begin() + static_cast<long>(i1));
            ps.stats = post::contact_force_statistics(fw, rw);
        }
        // Several contact wires (an overlap): each wire's share over the same window samples.
        if (rec.wires.size() > 1)
            for (const WireContactRecord& wr : rec.wires) {
                io::WireSummary ws;
                ws.name = wr.name;
                if (i1 > i0) {
                    long in_contact = 0;
                    double sum = 0.0;
                    for (std::size_t i = i0; i < i1; ++i) {
                        in_contact += wr.in_contact[i];
                        sum += wr.force_N[i];
                        ws.max_N = std::max(ws.max_N, wr.force_N[i]);
                    }
                    const double samples = static_cast<double>(i1 - i0);
                    ws.contact_time_percent = 100.0 * static_cast<double>(in_contact) / samples;
                    ws.mean_N = sum / samples;
                }
                ps.wires.push_back(ws);
            }
        // Uplift at the steady arms inside the window (ends included), largest over the run.
        for (const models::SupportRecord& sup : r.supports) {
            if (sup.s_m < from - 1e-6 || sup.s_m > to + 1e-6) continue;
            if (sup.max_uplift_m > ps.max_uplift_at_support_m) {
                ps.max_uplift_at_support_m = sup.max_uplift_m;
                ps.max_uplift_support_s_m = sup.s_m;
            }
        }
        // The head's vertical amplitude over the window (every pantograph model records the head).
        std::optional<double> head_amplitude;
        if (i1 > i0 && rec.head_height_m.size() >= i1) {
            const auto [lo, hi] = std::minmax_element(rec.head_height_m.begin() + static_cast<long>(i0),
                                                      rec.head_height_m.begin() + static_cast<long>(i1));
            head_amplitude = *hi - *lo;
        }
        if (ps.stats.samples > 0) {
            ps.en50367 = post::assess_en50367(ps.stats, s.speed_kmh, supply, ps.max_uplift_at_support_m,
                                              c.analysis.max_uplift_limit, head_amplitude);
        } else {  // never reached the window (e.g. an interrupted run): nothing assessed, not a pass
            ps.en50367.mean_target_N = post::mean_force_target_N(s.speed_kmh, supply);
            ps.en50367.mean_lower_N = post::mean_force_lower_N(s.speed_kmh, supply);
            post::mark_not_assessed(ps.en50367, "no sample in the analysis window");
        }
        // What the assessment did not see it cannot pass: a run that stopped early, or a window the
        // pantograph did not fully cover, is "not assessed" (its criteria stay, as information).
        if (!r.complete)
            post::mark_not_assessed(ps.en50367, "the run stopped before its end (" + r.stop_reason + ")");
        else if (ps.stats.samples > 0 && ps.window_partial)
            post::mark_not_assessed(ps.en50367, fmt::format("the pantograph covered only {:.1f}-{:.1f} m of the "
                                                            "{:.1f}-{:.1f} m window",
                                                            ps.window_covered_from_m, ps.window_covered_to_m, from, to));
        s.pantographs.push_back(ps);
    }
    s.events = r.events;
    const models::RunStats& st = r.stats;
    s.performance = {st.wall_s, st.simulated_s, st.steps, st.solves, st.dofs, st.initialisation_s, st.dt_s,
                     st.unconverged_steps, st.max_iterations_used};
    if (st.realtime) {
        const sim::RealtimeStats& rt = st.realtime_stats;
        s.realtime = io::RealtimeSummary{rt.steps, rt.late_steps, rt.max_lateness_s, rt.real_time_factor()};
    }
    if (c.simulation.solver == CatenarySolverKind::Modal && st.modal.modes > 0) s.modal = modal_summary_of(st);
    return s;
}

std::string supports_table(const Prepared& p) {
    // One row per steady arm (anchors and pinned wire ends have none); in overlaps two sections'
    // arms share a mast.
    std::string out = "s (m)     section  radius (m)  stagger (mm)  mast   lateral force (N)  vertical force (N)  "
                      "arm angle (deg)  arm\n";
    for (const models::SteadyArmInfo& a : p.catenary.steady_arms) {
        out += fmt::format("{:8.2f}  {:7d}  {:>10}  {:12.1f}  {:5}  {:17.1f}  {:18.1f}  {:15.1f}  {}{}\n", a.s_m,
                           a.section + 1, std::isinf(a.radius_m) ? std::string("inf") : fmt::format("{:.0f}", a.radius_m),
                           a.stagger_m * 1e3, a.mast_left ? "left" : "right", a.lateral_force_N, a.vertical_force_N,
                           a.angle_deg, a.pull_off ? "pull-off" : "push-off", a.end ? " (wire end)" : "");
    }
    return out;
}

namespace {
// Mesh resolution against the shortest wave the analysis sees (docs/convergence.md): a wave the
// pantograph sends ahead of it at the filter's cut-off f has the wavelength (C − v)/f on the
// contact wire. On the EN 50318 case 3.5 elements per such wavelength moved the extremes at
// 300 km/h by 7.4 % when the mesh was doubled, 4.8 (250 km/h) by 2.8 %, 7.1 by 1.6 % and 9.6 by
// 0.6 %: from about 7 the statistics are mesh-converged to 1–2 %. Damping of the short waves
// makes coarser meshes enough (the damped benchmark catenary changes by < 0.2 % from 4.6 to 9.2),
// so fewer than 7 is flagged for a check, not refused.
constexpr double kElementsPerWaveAhead = 7.0;
constexpr const char* kMeshAdvice =
    "the extremes of the contact force may not be mesh-converged; check by doubling "
    "catenary.mesh.elements_between_droppers (docs/convergence.md)";

// Contact-wire elements per wavelength (C − v)/f; NaN where it does not apply (v ≥ C).
double elements_per_wave_ahead(const Case& c, const models::CatenaryModel& m) {
    const double C = models::wave_speed(c.catenary.contact_wire);
    const double V = c.simulation.speed, f = c.analysis.filter_cutoff;
    const double h = m.counts.longest_contact_wire_element_m;
    if (V >= C || h <= 0.0 || f <= 0.0) return std::numeric_limits<double>::quiet_NaN();
    return (C - V) / f / h;
}

std::string mesh_resolution_line(const Case& c, const models::CatenaryModel& m) {
    const double h = m.counts.longest_contact_wire_element_m;
    std::string out = fmt::format("mesh            {} elements between droppers, contact-wire elements up to {:.3f} m",
                                  c.catenary.mesh.elements_between_droppers, h);
    const double per_wave = elements_per_wave_ahead(c, m);
    if (!std::isfinite(per_wave)) return out + "\n";
    out += fmt::format("; the wave ahead of the pantograph at {:g} Hz, (C - v)/f = {:.2f} m, spans {:.1f} of them ",
                       c.analysis.filter_cutoff, per_wave * h, per_wave);
    if (per_wave >= kElementsPerWaveAhead) return out + fmt::format("(>= {:g})\n", kElementsPerWaveAhead);
    return out + fmt::format("(< {:g} !: {})\n", kElementsPerWaveAhead, kMeshAdvice);
}
}  // namespace

namespace {

// One line: the source of the irregularities and the RMS of each channel over its samples
// (a bad measured file is reported here, with its file, line and column).
std::string irregularities_summary(const TrackConfig& t) {
    const TrackIrregularitiesConfig& c = t.irregularities;
    const geometry::TrackIrregularities irr = geometry::make_irregularities(t);
    std::string what;
    if (c.type == IrregularityType::Measured) what = "measured, " + c.file;
    else
        what = fmt::format("{}, seed {}, {:g}–{:g} m, s {:g}–{:g} m", option_name(c.spectrum), c.seed, c.wavelength_min,
                           c.wavelength_max, c.start, c.start + c.length);
    std::string rms;
    for (geometry::IrregularityChannel ch : geometry::kIrregularityChannels) {
        const geometry::IrregularityProfile& pr = geometry::channel_of(irr, ch);
        if (pr.is_zero()) continue;
        const auto [s0, s1] = pr.range();
        rms += fmt::format("{}{} {:.2f}", rms.empty() ? "" : ", ", geometry::channel_name(ch),
                           1e3 * geometry::profile_rms(pr, s0, s1));
    }
    return fmt::format("irregularities  {}; rms [mm]: {}\n", what, rms);
}

}  // namespace

std::string model_summary(const Prepared& p) {
    const Case& c = p.kase;
    const models::CatenaryModel& m = p.catenary;
    const double C = models::wave_speed(c.catenary.contact_wire);
    const double V = c.simulation.speed;
    std::string out;
    out += fmt::format("case            {}\n", c.name);
    out += fmt::format("track           {}\n", p.track->describe());
    if (c.track.irregularities.type != IrregularityType::None) out += irregularities_summary(c.track);
    double shortest = 1e300, longest = 0.0;
    for (std::size_t k = 0; k + 1 < m.support_s.size(); ++k) {
        shortest = std::min(shortest, m.support_s[k + 1] - m.support_s[k]);
        longest = std::max(longest, m.support_s[k + 1] - m.support_s[k]);
    }
    const std::string lengths = longest - shortest < 1e-9 ? fmt::format("{:.2f} m each", longest)
                                                          : fmt::format("{:.2f}–{:.2f} m", shortest, longest);
    out += fmt::format("spans           {} ({} entry + {} modelled + {} exit), {}; supports {:.1f} … {:.1f} m\n",
                       m.counts.spans, c.catenary.ends.entry_spans, c.catenary.spans, c.catenary.ends.exit_spans,
                       lengths, m.support_s.front(), m.support_s.back());
    if (!m.steady_arms.empty()) {
        int pull = 0;
        double min_lat = 1e300, max_angle = 0.0;
        for (const models::SteadyArmInfo& a : m.steady_arms) {
            pull += a.pull_off ? 1 : 0;
            if (a.end) continue;
            min_lat = std::min(min_lat, std::abs(a.lateral_force_N));
            max_angle = std::max(max_angle, a.angle_deg);
        }
        out += fmt::format("steady arms     {} pull-off, {} push-off (masts {})", pull,
                           static_cast<int>(m.steady_arms.size()) - pull, option_name(c.catenary.layout.masts));
        // [A] Design limits quoted in thesis §16.6.2 from its ref. [43]: lateral force at least 80 N
        // and steady-arm angle at most 20°; a stiff spot for the pantograph otherwise.
        if (min_lat < 1e300)
            out += fmt::format("; smallest lateral force {:.1f} N ({} 80 N), steepest arm {:.1f}° ({} 20°)", min_lat,
                               min_lat >= 80.0 ? ">=" : "< !", max_angle, max_angle <= 20.0 ? "<=" : "> !");
        out += "\n";
    }
    out += fmt::format("droppers        {}\n", m.counts.droppers);
    if (!c.catenary.droppers.span_tables.empty()) {
        // Which normalised span each span of the grid took (in order of the tables).
        std::string used;
        for (const SpanTableConfig& t : c.catenary.droppers.span_tables) {
            const auto n = std::count(m.span_table_m.begin(), m.span_table_m.end(), t.span_length);
            used += fmt::format("{}{:g} m x {}", used.empty() ? "" : ", ", t.span_length, n);
        }
        out += fmt::format("span tables     {} (spans per table: {})\n", c.catenary.droppers.span_tables.size(), used);
    }
    if (std::isfinite(m.init.max_dropper_length_difference_m))
        out += fmt::format("dropper lengths initialised minus span table: largest {:+.2f} mm (dropper at {:.2f} m)\n",
                           m.init.max_dropper_length_difference_m * 1e3, m.init.max_dropper_length_difference_s);
    out += fmt::format("nodes           {}\n", m.counts.nodes);
    out += fmt::format("elements        {} beams, {} bars (droppers and steady arms), {} spring-dampers\n", m.counts.beams,
                       m.counts.bars, m.counts.springs);
    out += fmt::format("DOFs            {} free\n", m.counts.dofs);
    {
        // Fixed ends (the default) print as before; a tensioned end says where, and the inertia its
        // tensioners put on the wire ends (catenary.ends.tensioning).
        const EndsConfig& e = c.catenary.ends;
        std::vector<std::string> where;
        for (const auto& [kind, name] : {std::pair{&e.tensioning_start, "start"}, std::pair{&e.tensioning_end, "end"},
                                         std::pair{&e.tensioning_overlap_anchors, "overlap anchors"}})
            if (*kind == Tensioning::BalanceWeight) where.emplace_back(name);
        std::string tension;
        if (!where.empty()) {
            std::string list = where.front();
            for (std::size_t i = 1; i < where.size(); ++i) list += (i + 1 == where.size() ? " and the " : ", the ") + where[i];
            tension = fmt::format("; balance weights at the {} (1:{:g}, inertia {:.2f} / {:.2f} t along the track at the "
                                  "contact wire / messenger end)",
                                  list, e.tensioner_ratio,
                                  1e-3 * models::tensioner_inertia_kg(c.catenary.contact_wire.tension, e.tensioner_ratio),
                                  1e-3 * models::tensioner_inertia_kg(c.catenary.messenger_wire.tension, e.tensioner_ratio));
        }
        if (!m.midpoint_anchor_s.empty()) {
            tension += fmt::format("; midpoint anchor{} at", m.midpoint_anchor_s.size() > 1 ? "s" : "");
            for (std::size_t i = 0; i < m.midpoint_anchor_s.size(); ++i)
                tension += fmt::format("{} {:.1f}", i == 0 ? "" : ",", m.midpoint_anchor_s[i]);
            tension += " m";
        }
        out += fmt::format("ends            {}{}\n", option_name(e.termination), tension);
    }
    out += fmt::format("wave speed      C = sqrt(T/rho) = {:.2f} m/s ({:.1f} km/h) on the contact wire\n", C, C * 3.6);
    out += fmt::format("EN 50119 check  speed {:.1f} km/h = {:.3f} C {} 0.7 C: {}\n", V * 3.6, V / C,
                       V < 0.7 * C ? "<" : ">=", V < 0.7 * C ? "pass" : "FAIL");
    out += mesh_resolution_line(c, m);
    // The step with the mesh: the pair the convergence study is about (docs/convergence.md).
    const double dt = models::time_step(c), dt_default = models::default_time_step(c);
    out += c.simulation.time_step > 0.0
               ? fmt::format("time step       {:g} ms (set in the case; the default is {:g} ms)\n", dt * 1e3,
                             dt_default * 1e3)
               : fmt::format("time step       {:g} ms (the default, docs/convergence.md)\n", dt * 1e3);
    out += fmt::format("initialisation  {} mesh update(s), {:.3f} s; contact wire deviation from design: "
                       "{:.2e} mm at droppers, {:.2e} mm at supports (limit 0.1 mm) vertically, {:.2e} mm in "
                       "position\n",
                       m.init.geometry_iterations, m.init.seconds, m.init.max_deviation_droppers_m * 1e3,
                       m.init.max_deviation_supports_m * 1e3, m.init.max_position_error_m * 1e3);
    out += fmt::format("dropper tension {:.1f} – {:.1f} N (static)\n", m.init.min_dropper_tension_N,
                       m.init.max_dropper_tension_N);
    out += fmt::format("pantographs     {}\n", c.pantographs.size());
    for (const PantographConfig& pc : c.pantographs) {
        const std::string kind = pc.model == PantographModel::Multibody ? std::string("multibody (docs/multibody-pantograph.md)")
                                                          : fmt::format("{} stages", pc.stages.size());
        out += fmt::format("  {}: {}, static force {:.1f} N, offset {:.1f} m\n", pc.name, kind, pc.static_force,
                           pc.offset);
    }
    return out;
}

std::string statistics_table(const io::Summary& s) {
    std::string out;
    for (const io::PantographSummary& p : s.pantographs) {
        out += fmt::format("pantograph {}  window {:.1f}–{:.1f} m  ({} samples, {})\n", p.name, p.window_from_m,
                           p.window_to_m, p.stats.samples, s.filter);
        if (p.window_partial)
            out += fmt::format("  WARNING: this pantograph covered only {:.1f}–{:.1f} m of the window; the statistics "
                               "are for that part\n", p.window_covered_from_m, p.window_covered_to_m);
        if (p.stats.samples == 0) {
            out += "  WARNING: no samples in the analysis window: nothing was assessed (statistics null in "
                   "summary.json, EN 50367 not assessed)\n";
            continue;
        }
        out += p.en50367.mean_lower_N
                   ? fmt::format("  mean Fm                {:9.2f} N   (EN 50367 band {:.1f}–{:.1f} N)\n", p.stats.mean_N,
                                 *p.en50367.mean_lower_N, p.en50367.mean_target_N)
                   : fmt::format("  mean Fm                {:9.2f} N   (EN 50367 target {:.1f} N)\n", p.stats.mean_N,
                                 p.en50367.mean_target_N);
        out += fmt::format("  standard deviation     {:9.2f} N\n", p.stats.std_N);
        out += fmt::format("  statistical max Fm+3s  {:9.2f} N\n", p.stats.stat_max_N);
        out += fmt::format("  statistical min Fm-3s  {:9.2f} N\n", p.stats.stat_min_N);
        out += fmt::format("  actual max             {:9.2f} N\n", p.stats.max_N);
        out += fmt::format("  actual min             {:9.2f} N\n", p.stats.min_N);
        out += fmt::format("  loss of contact        {:9.3f} %\n", p.stats.loss_of_contact_percent);
        out += fmt::format("  max uplift at support  {:9.2f} mm  (at {:.1f} m)\n", p.max_uplift_at_support_m * 1e3,
                           p.max_uplift_support_s_m);
        for (const auto& c : p.en50367.criteria) {
            const bool metres = c.quantity.find("uplift") != std::string::npos || c.quantity.find("amplitude") != std::string::npos;
            const bool percent = c.quantity == "loss of contact";
            out += fmt::format("  EN 50367 {:<37} {:>9.{}f} {:<3} {} -> {}\n", c.quantity,
                               metres ? c.value * 1e3 : c.value, percent ? 3 : 2, metres ? "mm" : percent ? "%" : "N",
                               c.rule, c.pass ? "pass" : "FAIL");
        }
        out += fmt::format("  EN 50367 verdict: {}{}\n", post::to_string(p.en50367.verdict),
                           p.en50367.verdict == post::Verdict::NotAssessed ? " (" + p.en50367.not_assessed + ")" : "");
        if (s.en50318_reference_case)
            out += "  (this is an EN 50318 reference case, for validating the simulation method: the EN 50367 verdict "
                   "above assesses its reference pantograph; the EN 50318 comparison is `railcosim validate en50318`)\n";
    }
    return out;
}

namespace {
// A warning: on standard error at once (also with -q: it silences progress, not warnings) and kept
// for summary.json.
void warn(std::vector<io::Warning>& out, const char* code, std::string message) {
    std::fprintf(stderr, "railcosim: warning: %s\n", message.c_str());
    out.push_back({code, std::move(message)});
}

// Warnings for an analysis window that reaches into the parts of a record the statistics should not
// see: the transient after the start (the standards discard the first 2–3 spans after first
// contact, thesis §11.2.5; here, fewer than 2 supports passed before the window opens) and the end
// of the record, where the zero-phase filter's edge error has not decayed (4 cut-off periods: the
// filtered EN 50318 force is within 1 mN of a long-padded one from there on).
void warn_about_window_edges(const Prepared& prep, const models::RunResult& r, io::Summary& s) {
    const Case& c = prep.kase;
    for (std::size_t p = 0; p < r.pantographs.size() && p < s.pantographs.size(); ++p) {
        const models::PantographRecord& rec = r.pantographs[p];
        const io::PantographSummary& ps = s.pantographs[p];
        if (rec.position_m.empty() || ps.stats.samples == 0) continue;
        const double start = rec.position_m.front(), end = rec.position_m.back();
        long passed = 0;
        for (double sup : prep.catenary.support_s) passed += sup > start + 1e-6 && sup <= ps.window_from_m + 1e-6;
        if (ps.window_from_m > start - 1e-6 && passed < 2)
            warn(s.warnings, "window_start_transient",
                 fmt::format("pantograph '{}': the analysis window opens at {:.1f} m, {} support(s) after its start at "
                             "{:.1f} m: the start transient is in the statistics (the standards discard the first 2-3 "
                             "spans after first contact); give analysis.window a later start",
                             rec.name, ps.window_from_m, passed, start));
        const double edge = 4.0 / c.analysis.filter_cutoff * c.simulation.speed;
        if (r.complete && end - ps.window_to_m < edge)
            warn(s.warnings, "window_filter_edge",
                 fmt::format("pantograph '{}': the analysis window closes at {:.1f} m, {:.1f} m before the end of the "
                             "run (less than 4 periods of the {:g} Hz filter, {:.1f} m): the filter's edge is in the "
                             "statistics; end the window earlier or run further",
                             rec.name, ps.window_to_m, end - ps.window_to_m, c.analysis.filter_cutoff, edge));
        if (ps.window_partial)
            warn(s.warnings, "window_partial",
                 fmt::format("pantograph '{}' covered only {:.1f}-{:.1f} m of the {:.1f}-{:.1f} m window: the "
                             "statistics are for that part and EN 50367 is not assessed",
                             rec.name, ps.window_covered_from_m, ps.window_covered_to_m, ps.window_from_m,
                             ps.window_to_m));
        if (ps.stats.samples == 0)
            warn(s.warnings, "window_not_reached",
                 fmt::format("pantograph '{}': no sample in the analysis window: nothing was assessed", rec.name));
    }
}
}  // namespace

io::Summary run_case(const std::string& case_path, const std::string& out_dir, const RunOptions& options) {
    const bool quiet = options.quiet;
    io::ensure_output_directory(out_dir);
    const Prepared prep = [&] {
        // Nothing of this case is written yet: Ctrl-C ends the process at once. (In `validate`, the
        // cases already run keep their complete results; the table is not printed.)
        const ImmediateStopSignals stop_now;
        return prepare(case_path, options.overrides);
    }();
    std::vector<io::Warning> warnings;  // for summary.json
    if (const double per_wave = elements_per_wave_ahead(prep.kase, prep.catenary); per_wave < kElementsPerWaveAhead)
        warn(warnings, "mesh_coarse_for_speed",
             fmt::format("{} elements between droppers give {:.1f} contact-wire elements per wave running ahead of the "
                         "pantograph at {:g} Hz (fewer than {:g}): {}",
                         prep.kase.catenary.mesh.elements_between_droppers, per_wave, prep.kase.analysis.filter_cutoff,
                         kElementsPerWaveAhead, kMeshAdvice));
    // The modal solver does not meet its accuracy target on every case (docs/modal-solver.md, issue
    // 19): say so in every run that uses it, so that no one signs an assessment made with it unawares.
    if (prep.kase.simulation.solver == CatenarySolverKind::Modal)
        warn(warnings, "modal_solver_experimental",
             "simulation.solver: modal is experimental: with the default cut-off it is within 1 % of the direct "
             "solver on EN 50318 at 250 and 300 km/h and on the benchmark catenary at 300 km/h, but the R 4000 m "
             "curve and the two-pantograph case were not run at it, and the other cases are not studied "
             "(docs/modal-solver.md); use the direct solver for an assessment");
    // Outputs of an earlier run in the same directory go first, so that a run that fails later
    // never leaves an old summary.json ("complete": true) beside its own partial files.
    {
        namespace fs = std::filesystem;
        std::error_code ec;
        io::remove_stale_temporaries(out_dir);  // a killed run's results.h5.tmp-<pid>, ...
        for (const char* f : {"summary.json", "results.h5", "report.html", "catenary.pvd", "pantographs.pvd"})
            fs::remove(fs::path(out_dir) / f, ec);
        fs::remove_all(fs::path(out_dir) / "animation", ec);
        for (const auto& e : fs::directory_iterator(out_dir, ec))
            if (e.path().filename().string().rfind("contact_force_", 0) == 0 && e.path().extension() == ".csv")
                fs::remove(e.path(), ec);
    }
    if (options.verbose) std::fputs(model_summary(prep).c_str(), stderr);
    Progress progress(fmt::format("run {}", std::filesystem::path(case_path).filename().string()),
                      quiet ? Progress::Mode::Quiet : Progress::Mode::Auto);
    const CosimMode cosim = options.cosim.value_or(prep.kase.simulation.cosim);
    const models::ProgressFn on_progress = [&](double done, double total) { progress.update(done, total); };
    const models::RunControls controls{.realtime = options.realtime};
    models::RunResult r;
    try {  // as in prepare(): a case error found by the run, at the file's line
        r = cosim == CosimMode::None
                ? models::run_pantograph_catenary(prep.kase, *prep.track, prep.catenary, on_progress, controls)
                : run_cosimulated(prep, cosim, case_path, options.overrides, on_progress, controls);
    } catch (const InputError& e) {
        io::rethrow_in_case_file(e, case_path, options.overrides);
    }
    progress.finish();
    if (r.stats.unconverged_steps > 0)
        warn(warnings, "unconverged_steps",
             fmt::format("{} time step(s) ended without the nonlinear forces converging to simulation.tolerance in {} "
                         "iterations: check the contact stiffness and the time step",
                         r.stats.unconverged_steps, prep.kase.simulation.max_iterations));
    if (options.verbose) {
        const models::RunStats& st = r.stats;
        std::fprintf(stderr,
                     "run: %ld steps of %.4g ms, %ld solves (%ld low-rank columns), %ld unconverged steps, at most %d "
                     "iterations per step; %.2f s wall for %.3f s simulated (real-time factor %.2f)\n",
                     st.steps, st.dt_s * 1e3, st.solves, st.influence_columns, st.unconverged_steps,
                     st.max_iterations_used, st.wall_s, st.simulated_s, st.simulated_s > 0 ? st.wall_s / st.simulated_s : 0.0);
        if (st.mb_steps > 0)
            std::fprintf(stderr, "MB side: %ld CVODE steps, %ld right-hand sides, %ld Jacobians, %ld projections\n",
                         st.mb_steps, st.mb_rhs_evals, st.mb_jac_evals, st.mb_projections);
    }
    // The 20 Hz filter once per pantograph: for the statistics, the CSV and results.h5.
    std::vector<std::vector<double>> filtered;
    for (std::size_t p = 0; p < r.pantographs.size(); ++p) filtered.push_back(filtered_force(prep.kase, r, p));
    io::Summary s = assess(prep, r, filtered);
    s.performance.peak_rss_MB = peak_rss_MB();
    if (options.verbose && s.modal) std::fputs(modal_run_lines(*s.modal).c_str(), stderr);
    s.warnings = std::move(warnings);
    s.overrides = options.overrides;
    warn_about_window_edges(prep, r, s);
    // The filtered force is a channel too (derived after the run): results.h5 and the CSV column 4.
    for (std::size_t p = 0; p < r.pantographs.size(); ++p) {
        const std::string& name = r.pantographs[p].name;
        ChannelSpec spec{.path = models::pantograph_channel(name, "force_filtered"), .unit = "N",
                         .long_name = "contact force, zero-phase low-pass filtered as in the assessment "
                                      "(analysis.filter_cutoff, analysis.filter_order); summary.json statistics are "
                                      "computed from this channel",
                         .dims = {models::pantograph_channel(name, "time")}};
        spec.csv_file = models::contact_force_csv(name);
        spec.csv_column = "force_filtered_N";
        spec.csv_order = models::kCsvOrderFiltered;
        r.channels.declare(std::move(spec), std::move(filtered[p]));
    }
    // Assessed at every step; the outputs at output.sample_interval.
    r.channels.keep_every(1, r.output_every);
    for (models::PantographRecord& rec : r.pantographs) models::keep_output_samples(rec, r.output_every);
    // Events (a contact wire that left a strip while in contact): on the terminal as well.
    for (const ContactEvent& e : r.events)
        std::fprintf(stderr, "railcosim: event: %s: contact wire '%s' left the usable length of the strip of pantograph '%s' "
                             "at t = %.4f s, s = %.2f m (%.3f m from the strip centre)\n",
                     e.kind.c_str(), e.wire.c_str(), e.pantograph.c_str(), e.time_s, e.position_m, e.lateral_m);
    io::write_channel_csvs(out_dir, r.channels);
    // results.h5: every recorded channel (docs/results-format.md), also for an incomplete run.
    io::ResultsH5Input h5;
    h5.kase = &prep.kase;
    h5.case_sha256 = s.case_sha256;
    h5.version = s.version;
    h5.commit = s.commit;
    h5.date_utc = utc_now_iso8601();
    h5.complete = r.complete;
    h5.stop_reason = r.stop_reason;
    h5.channels = &r.channels;
    h5.events = &r.events;
    h5.summary_json = io::to_json(s).dump(2) + "\n";
    io::write_results_h5((std::filesystem::path(out_dir) / "results.h5").string(), h5);
    if (options.animation) {
        double strip = 0.0;
        for (const PantographConfig& pc : prep.kase.pantographs) strip = std::max(strip, pc.strip_length);
        io::write_vtk_series(out_dir, models::catenary_record(r.channels), r.pantographs, strip, options.animation_scale);
    }
    // summary.json last of the results: its presence with "complete": true marks a finished run.
    io::write_summary((std::filesystem::path(out_dir) / "summary.json").string(), s);
    // The report reads summary.json and results.h5; it is written even for an incomplete run
    // (its title block then says INCOMPLETE).
    if (options.report) {
        const int rc = generate_report(out_dir, options.source_dir, quiet);
        if (rc != 0 && stop_signal() != 0)
            throw Interrupted(stop_signal(), "interrupted while writing the report; the other results are complete");
        if (rc != 0)
            throw std::runtime_error(fmt::format("the report could not be written (tools/report.py exit status {}); "
                                                 "the other results in {} are complete", rc, out_dir));
    }
    if (r.interrupted_by) throw Interrupted(r.interrupted_by, r.stop_reason + "; results so far are kept, marked incomplete");
    if (!r.complete) throw NumericalError(r.stop_reason + " (results so far are kept, marked incomplete)");
    return s;
}

}  // namespace railcosim::app
