#include "models/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <fmt/format.h>
#include <memory>

#include "core/error.hpp"
#include "fem/modal_cache.hpp"
#include "models/catenary_subsystem.hpp"
#include "models/pantograph.hpp"
#include "models/pantograph_side.hpp"
#include "models/pantograph_wire_coupling.hpp"
#include "models/recorders.hpp"
#include "sim/time_loop.hpp"

namespace railcosim::models {
namespace {

// Penetration giving the static contact force under the contact law.
double static_penetration(const contact::ContactLaw& law, double force_N) {
    if (law.kind == contact::ContactLaw::Kind::Penalty) return force_N / law.stiffness;
    return std::pow(force_N / law.stiffness, 1.0 / law.exponent);
}

}  // namespace

// 0.125 ms: with the default mesh (24 elements between droppers) halving it or doubling the mesh
// changes no EN 50318 statistic by more than 0.51 % (Fm − 3σ at 300 km/h when halving;
// docs/convergence.md). 0.25 ms (the default until 2026-12-14) misses that 1 % rule at 300 km/h:
// the actual maximum moves by 1.02 % when the step is halved, Fm − 3σ by 1.63 % and the actual
// minimum by 1.35 % when the mesh is doubled. 1 ms underestimates σ by 11 % at 300 km/h.
double default_time_step(const Case&) { return kDefaultTimeStep_s; }

// The modal solver's default cut-off (docs/modal-solver.md, "Default cut-off"), two terms.
// The filter term: a wave of frequency f running along the contact wire at c = sqrt(T/ρ), in the
// pantograph's direction, is met at f (1 − V/c); the modes whose forward waves the pantograph
// meets within the contact force's filter band (analysis.filter, 20 Hz) are those up to
// f_filter / (1 − V/c): 63.5 Hz at 300 km/h on EN 50318, 46.5 Hz at 250 km/h. kModalCutoffMargin
// multiplies it (the accuracy study's choice: 2). The Doppler rule alone is not enough below
// 300 km/h: the cut-off sweep (2026-12-25) left Fmin 2.17 % off at 250 km/h with its 94 Hz, 0.93 %
// with 110 Hz (and 300 km/h 2.63 % at 110 Hz, 0.93 % at its 127 Hz). So that term is also at least
// kFloorFactor · f_filter: 5.5, 110 Hz for the 20 Hz filter, the cheapest of the cut-offs run (80,
// 94, 110, 127 Hz) that keeps every statistic within 1 % at 250 km/h.
// The dropper term, f_d,max (docs/modal-solver.md, "Why the benchmark catenary converges
// slowly"): the benchmark catenary (stiffer droppers, f_d 235–275 Hz) misses 1 % with the filter
// term's 116 Hz (Fm − 3σ 5.6 %) and meets it only with the modes up to its stiffest dropper's
// clamp frequency (276 Hz: 0.37 %); the droppers' own motion, released and re-tensioned under the
// pantograph, is then integrated rather than taken statically. No factor fitted. EN 50318 (f_d
// 168.3 Hz): 169 Hz at 250 and 300 km/h, worst 0.29 % and 0.94 %.
DropperClampFrequencies dropper_clamp_frequencies(const Case& c, const CatenaryModel& cat) {
    DropperClampFrequencies out;
    out.droppers = cat.dropper_bars.size();
    const double m_cw = c.catenary.contact_wire.claw_mass, m_mw = c.catenary.messenger_wire.claw_mass;
    if (cat.dropper_bars.empty() || !(m_cw > 0.0) || !(m_mw > 0.0)) return out;
    out.k_min_N_per_m = std::numeric_limits<double>::infinity();
    for (int b : cat.dropper_bars) {
        const double k = cat.fe.bars.at(static_cast<std::size_t>(b)).k_axial_N_per_m;
        out.k_min_N_per_m = std::min(out.k_min_N_per_m, k);
        out.k_max_N_per_m = std::max(out.k_max_N_per_m, k);
    }
    const double inv_m = 1.0 / m_cw + 1.0 / m_mw;
    const auto f = [inv_m](double k) { return std::sqrt(k * inv_m) / (2.0 * std::numbers::pi); };
    out.f_min_hz = f(out.k_min_N_per_m);
    out.f_max_hz = f(out.k_max_N_per_m);
    out.defined = true;
    return out;
}

ModalCutoffTerms default_modal_cutoff_terms(const Case& c, const CatenaryModel& cat) {
    constexpr double kFloorFactor = 5.5;
    ModalCutoffTerms t;
    const double wave = std::sqrt(c.catenary.contact_wire.tension / c.catenary.contact_wire.mass_per_length);
    t.doppler_hz = c.analysis.filter_cutoff * kModalCutoffMargin / (1.0 - c.simulation.speed / wave);
    t.floor_hz = c.analysis.filter_cutoff * kFloorFactor;
    t.filter_term_hz = std::max(t.doppler_hz, t.floor_hz);
    t.dropper = dropper_clamp_frequencies(c, cat);
    t.cutoff_hz = std::ceil(std::max(t.filter_term_hz, t.dropper.f_max_hz));
    return t;
}

double default_modal_cutoff_hz(const Case& c, const CatenaryModel& cat) { return default_modal_cutoff_terms(c, cat).cutoff_hz; }

double time_step(const Case& c) { return c.simulation.time_step > 0.0 ? c.simulation.time_step : default_time_step(c); }

namespace {

// A recorder timed as an item of the modal step's profile (fem::ModalStepProfile; profile null: not timed).
class ProfiledRecorder final : public sim::Recorder {
public:
    ProfiledRecorder(sim::Recorder& inner, fem::ModalStepProfile* profile) : inner_(inner), profile_(profile) {}
    void record(long step, double t_s) override {
        if (!profile_) return inner_.record(step, t_s);
        fem::ModalStepProfile::Scope timer(*profile_, fem::ModalStepProfile::Recording);
        inner_.record(step, t_s);
    }

private:
    sim::Recorder& inner_;
    fem::ModalStepProfile* profile_;
};

// What the modal solver does not run (yet): refused before anything is solved.
void check_modal_supported(const Case& c, const CatenaryModel& cat, bool cosimulated) {
    const SourceRef& at = c.simulation.start_source;
    if (cosimulated)
        throw InputError(at.file, at.line, "simulation.solver",
                         "modal: the co-simulated pantographs (simulation.cosim / --cosim) are not verified with the "
                         "modal solver yet: use solver: direct");
    if (cat.contact_wires.size() > 1)
        throw InputError(at.file, at.line, "simulation.solver",
                         "modal: catenaries with several contact wires (overlaps) are not verified with the modal "
                         "solver yet: use solver: direct");
}

// The run's input checks that need the built catenary, before anything is solved: each
// pantograph's start position on the catenary (returned), and a pantograph model the monolithic
// run can solve.
std::vector<double> prepare_start_positions(const Case& c, const CatenaryModel& cat, bool cosimulated) {
    const double start = c.simulation.start_position;  // default 0: the first support of the first modelled span
    const std::size_t np = c.pantographs.size();
    std::vector<double> s_start(np);
    for (std::size_t p = 0; p < np; ++p) {
        s_start[p] = start - c.pantographs[p].offset;
        if (s_start[p] < cat.support_s.front() || s_start[p] > cat.support_s.back())
            throw InputError(c.pantographs[p].source.file, c.pantographs[p].source.line,
                             fmt::format("pantographs[{}].offset", p),
                             fmt::format("the pantograph would start at {:.1f} m, outside the catenary ({:.1f}–{:.1f} m)",
                                         s_start[p], cat.support_s.front(), cat.support_s.back()));
    }
    if (!cosimulated)
        for (std::size_t p = 0; p < np; ++p)
            if (c.pantographs[p].model != PantographModel::Lumped)
                throw InputError(c.pantographs[p].source.file, c.pantographs[p].source.line,
                                 c.pantographs[p].source.key + ".model",
                                 "model " + std::string(option_name(c.pantographs[p].model)) + " runs only on the multibody engine: use "
                                 "simulation.cosim: in-process or processes (or --cosim)");
    return s_start;
}

// The run: its parts built from the case (the catenary's FE subsystem, the pantographs, their
// contact coupling, the recorders), the coupled static start, then the one time loop.
RunResult run_with(const Case& c, const geometry::TrackGeometry& track, const CatenaryModel& cat,
                   cosim::MbSubsystem* mb, const ProgressFn& progress, RunControls controls) {
    using clock = std::chrono::steady_clock;
    const auto wall0 = clock::now();
    RunResult res;
    const double dt = time_step(c);
    const double V = c.simulation.speed;
    const double start = c.simulation.start_position;
    const double end = c.simulation.end_position != 0.0 ? c.simulation.end_position : cat.last_span_end_s;
    std::vector<double> s_start = prepare_start_positions(c, cat, mb != nullptr);
    const std::size_t np = c.pantographs.size();

    std::unique_ptr<PantographSide> side;
    if (mb) {
        side = make_cosimulated_side(*mb, np);
    } else {
        std::vector<LumpedPantograph> pantos;
        for (std::size_t p = 0; p < np; ++p)
            pantos.emplace_back(c.pantographs[p], track, V, s_start[p], dt, equilibrium_head_height(c, c.pantographs[p]));
        side = make_lumped_side(std::move(pantos));
    }
    // The position of the first pantograph, for the stop messages.
    auto where = [&side]() { return fmt::format("pantograph at s = {:.2f} m", side->output(0).base_position_m); };
    if (c.simulation.solver == CatenarySolverKind::Modal) check_modal_supported(c, cat, mb != nullptr);
    CatenarySubsystem catenary(cat.fe, where);
    PantographWireCoupling contact(c, track, cat, catenary, *side, std::move(s_start), dt, res.events);
    res.stats.dt_s = dt;
    res.stats.dofs = catenary.system().n;
    res.stats.initialisation_s = cat.init.seconds;

    Eigen::VectorXd d_unloaded;
    const Eigen::VectorXd d0 = contact.static_start(d_unloaded);
    CatenaryStepping stepping;
    stepping.dt_s = dt;
    stepping.hht = c.simulation.integrator == IntegratorKind::Hht;
    stepping.hht_alpha = c.simulation.hht_alpha;
    stepping.verify_low_rank = c.simulation.verify_low_rank;
    if (c.simulation.solver == CatenarySolverKind::Modal) {
        stepping.modal = true;
        res.stats.modal_rule = default_modal_cutoff_terms(c, cat);
        res.stats.modal_cutoff_from_case = c.simulation.modal_cutoff > 0.0;
        stepping.modal_cutoff_hz = res.stats.modal_cutoff_from_case ? c.simulation.modal_cutoff : res.stats.modal_rule.cutoff_hz;
        stepping.modal_basis_cutoff_hz = controls.modal_basis_cutoff_hz;
        stepping.mode_cache_dir = fem::default_mode_cache_dir();
        // The recorders read the supports every step (their uplift n·u: the translations along
        // which the track normal has a component, the vertical one alone on a level track) and
        // the whole state at each catenary frame.
        std::vector<int> support_dofs;
        RAILCOSIM_CHECK(cat.cw_support_s.size() == cat.cw_support_nodes.size(),
                        "catenary model: cw_support_s needs one track position per cw_support_nodes entry");
        for (std::size_t j = 0; j < cat.cw_support_nodes.size(); ++j) {
            const Eigen::Vector3d normal = track.frame(cat.cw_support_s[j]).normal();
            for (int k = 0; k < 3; ++k)
                if (normal[k] != 0.0) support_dofs.push_back(catenary.system().free_dof(cat.cw_support_nodes[j], k));
        }
        catenary.keep_current(support_dofs);
        if (c.output.catenary_nodes != CatenaryNodes::None)
            catenary.full_state_every(std::max(1L, static_cast<long>(std::llround(c.output.catenary_interval / dt))));
    }
    catenary.start(d0, stepping, 64 + 32 * static_cast<int>(np * contact.wires()));
    contact.start();
    res.stats.modal = catenary.modal_info();
    const double distance = end - start;
    sim::LoopConfig loop;
    // Stop on or just before the end position: a strip exactly at the wire's last node is not lost.
    loop.steps = static_cast<long>(std::floor(distance / (V * dt) * (1.0 - 1e-12)));
    loop.max_iterations = c.simulation.max_iterations;
    loop.tolerance = c.simulation.tolerance;
    // The parts' channels and the one recorder that samples them after each committed step.
    CatenaryChannels catenary_channels(c, track, cat, catenary, d_unloaded, dt, res.channels);
    PantographChannels pantograph_channels(c, cat, catenary, contact, *side, loop.steps, res.channels);
    sim::ChannelRecorder recorder(res.channels);
    recorder.add(catenary_channels, 1);
    recorder.add(catenary_channels.frames(), catenary_channels.frame_every_steps());
    recorder.add(pantograph_channels, 1);
    res.output_every = c.output.sample_interval > 0.0
                           ? std::max(1L, static_cast<long>(std::llround(c.output.sample_interval / dt)))
                           : 1L;

    sim::RunControl control(loop.steps, progress ? sim::RunControl::ProgressFn([&](double t) { progress(V * t, distance); })
                                                 : sim::RunControl::ProgressFn(),
                            where);
    sim::WallClockPacer pacer;
    if (controls.realtime) control.pace_with(&pacer);
    sim::LeadingSubsystem* const leading[] = {side.get()};
    sim::Subsystem* const with_fe[] = {side.get()};
    sim::Coupling* const couplings[] = {&contact};
    // RAILCOSIM_MODAL_PROFILE=1: the recorders' time is an item of the modal step's profile.
    fem::ModalStepProfile* const profile = catenary.modal_profile();
    ProfiledRecorder profiled(recorder, profile && profile->on ? profile : nullptr);
    sim::Recorder* const recorders[] = {&profiled};
    sim::RunStatus status;
    const sim::LoopStats ls =
        sim::run_time_loop(catenary, side->leads() ? std::span(leading) : std::span<sim::LeadingSubsystem* const>(),
                           side->leads() ? std::span<sim::Subsystem* const>() : std::span(with_fe), couplings, recorders,
                           loop, control, status);

    res.stop_reason = status.stop_reason;
    res.interrupted_by = status.interrupted_by;
    res.complete = res.stop_reason.empty();
    res.stats.steps = ls.steps;
    res.stats.unconverged_steps = ls.unconverged_steps;
    res.stats.max_iterations_used = ls.max_iterations_used;
    res.stats.low_rank_error = catenary.low_rank_error();
    res.stats.solves = catenary.solves();
    res.stats.influence_columns = catenary.influence_columns();
    res.stats.simulated_s = catenary.time_s();
    res.stats.realtime = controls.realtime;
    res.stats.realtime_stats = pacer.stats();
    if (profile && profile->on) std::fputs(profile->table(res.stats.modal.modes).c_str(), stderr);
    // The typed records the assessment reads (post), from the channels.
    std::vector<std::string> names;
    for (const PantographConfig& pc : c.pantographs) names.push_back(pc.name);
    res.pantographs = pantograph_records(res.channels, names);
    res.supports = support_records(res.channels);
    res.stats.wall_s = std::chrono::duration<double>(clock::now() - wall0).count();
    return res;
}
}  // namespace

double equilibrium_head_height(const Case& c, const PantographConfig& pc) {
    return c.catenary.contact_wire_height - pc.roof_height - contact_wire_radius(c.catenary) +
           static_penetration(contact_law(c.contact), pc.static_force);
}

RunResult run_pantograph_catenary(const Case& c, const geometry::TrackGeometry& track, const CatenaryModel& cat,
                                  const ProgressFn& progress, RunControls controls) {
    return run_with(c, track, cat, nullptr, progress, controls);
}

RunResult run_pantograph_catenary(const Case& c, const geometry::TrackGeometry& track, const CatenaryModel& cat,
                                  cosim::MbSubsystem& mb, const ProgressFn& progress, RunControls controls) {
    return run_with(c, track, cat, &mb, progress, controls);
}

namespace {
template <class T>
void keep_every(std::vector<T>& v, long every) {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < v.size(); i += static_cast<std::size_t>(every)) v[kept++] = v[i];
    v.resize(kept);
}
}  // namespace

void keep_output_samples(PantographRecord& rec, long every) {
    if (every <= 1) return;
    for (auto* v : {&rec.time_s, &rec.position_m, &rec.force_N, &rec.lateral_on_strip_m, &rec.head_height_m}) keep_every(*v, every);
    keep_every(rec.contact_point_W, every);
    for (auto* stages : {&rec.stage_height_m, &rec.stage_velocity_m_s, &rec.stage_acceleration_m_s2})
        for (std::vector<double>& v : *stages) keep_every(v, every);
    for (WireContactRecord& w : rec.wires) {
        keep_every(w.force_N, every);
        keep_every(w.lateral_on_strip_m, every);
        keep_every(w.in_contact, every);
        keep_every(w.contact_point_W, every);
    }
}

void keep_output_samples(std::vector<double>& series, long every) {
    if (every > 1) keep_every(series, every);
}

}  // namespace railcosim::models
