// `railcosim check|run` for vehicle cases (app/vehicle_case.hpp).
#include "app/vehicle_case.hpp"

#include <fmt/format.h>
#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "app/build_info.hpp"
#include "app/cosim_run.hpp"
#include "app/report.hpp"
#include "app/vehicle_outputs.hpp"
#include "core/clock.hpp"
#include "core/error.hpp"
#include "core/interrupt.hpp"
#include "core/progress.hpp"
#include "geometry/irregularities.hpp"
#include "geometry/track_factory.hpp"
#include "io/atomic_file.hpp"
#include "io/case_overrides.hpp"
#include "io/hash.hpp"
#include "io/profile_reader.hpp"
#include "models/wheel_rail_coupling.hpp"
#include "post/en14363.hpp"

namespace railcosim::app {

namespace {

contact::ProfilePoints to_points(const io::RawProfile& r) { return {r.y_m, r.z_m, r.line, r.file, r.is_wheel}; }

contact::ContactMaterial material_of(const io::VehicleWheelRailConfig& w) {
    contact::ContactMaterial m;
    m.G_Pa = w.shear_modulus_Pa;
    m.nu = w.poisson_ratio;
    m.mu = w.friction;
    m.restitution = w.restitution;
    m.restitution_speed_mps = w.restitution_speed_mps;
    m.normal_contact = w.normal_contact == io::WheelRailNormalContact::Hertz           ? contact::NormalContactMethod::Hertz
                       : w.normal_contact == io::WheelRailNormalContact::KikPiotrowski ? contact::NormalContactMethod::KikPiotrowski
                                                                                : contact::NormalContactMethod::Auto;
    m.creep_model = w.creep_model == io::WheelRailCreepModel::Polach   ? contact::CreepModel::Polach
                    : w.creep_model == io::WheelRailCreepModel::Kalker ? contact::CreepModel::KalkerLinear
                                                                       : contact::CreepModel::Fastsim;
    return m;
}

// The flange angle of Nadal's limit, rad: the steepest slope of the flange face that meets the
// rail's gauge corner, where the radius falls outward (dr/da < 0, tan β < 0 on the meridian of
// contact/wheel_rail_profile.hpp); the back of the flange (radius rising outward) is left out.
double steepest_flange_angle(const contact::WheelRailPair& pair) {
    double best = 0.0;
    for (double t : pair.wheel(0).tan_beta)
        if (t < 0.0 && t > -1e299) best = std::max(best, std::atan(-t));
    return best;
}

// [A] Fade-in of the irregularities: zero up to s_from (1 m ahead of the leading wheelset's start), then a
// cosine ramp w = (1 − cos(π (s − s_from)/L))/2 over L = fade_m, 1 beyond. Why: the vehicle starts
// in its design position on the ideal rails; irregularities already present under its wheels
// would be initial penetrations of millimetres, an impact that the undamped rigid-track Hertz
// contact rings with for seconds (and the static wheel loads at rest would not be the design ones).
// Resampled every 0.05 m (the profiles are shape-preserving splines; 0.05 m resolves the 3 m
// shortest wavelength by 60 samples), windowed (geometry/irregularity_window.hpp): the samples of
// 100 m are made when the wheels reach them and a few such chunks kept, so the memory does not grow
// with the length of the run; bit-identical to resampling the whole length at once.
class FadedKnots final : public geometry::IrregularityKnots {
public:
    FadedKnots(geometry::IrregularityProfile base, double s0, std::size_t n, double s_from, double fade_m)
        : base_(std::move(base)), s0_(s0), n_(n), s_from_(s_from), fade_m_(fade_m) {}
    std::size_t size() const override { return n_; }
    double knot(std::size_t i) const override { return s0_ + 0.05 * static_cast<double>(i); }
    void values(std::size_t first, std::size_t count, double* y) const override {
        for (std::size_t j = 0; j < count; ++j) {
            const double s = knot(first + j);
            const double x = (s - s_from_) / fade_m_;
            const double w = x <= 0.0 ? 0.0 : x >= 1.0 ? 1.0 : 0.5 * (1.0 - std::cos(M_PI * x));
            y[j] = w * base_.value(s);
        }
    }

private:
    geometry::IrregularityProfile base_;  // shares the base's chunks (if windowed)
    double s0_;
    std::size_t n_;
    double s_from_, fade_m_;
};

geometry::TrackIrregularities faded(const geometry::TrackIrregularities& irr, double s_from, double fade_m) {
    geometry::TrackIrregularities out;
    for (geometry::IrregularityChannel ch : geometry::kIrregularityChannels) {
        const geometry::IrregularityProfile& p = geometry::channel_of(irr, ch);
        if (p.is_zero()) continue;
        const auto [a, b] = p.range();
        const double s0 = std::min(a, s_from) - 1.0, s1 = std::max(b, s_from + fade_m) + 1.0;
        const auto n = static_cast<std::size_t>(std::ceil((s1 - s0) / 0.05)) + 1;
        geometry::channel_of(out, ch) =
            geometry::IrregularityProfile(std::make_shared<const FadedKnots>(p, s0, n, s_from, fade_m), 2000);
    }
    return out;
}

const char* mode_name(io::TrackModelOption m) {
    return io::option_names(m)[static_cast<std::size_t>(m)].data();
}

// The flexible track of the case on the rails of the wheel–rail pair (the two rail models must be
// the same: models/wheel_rail_coupling.hpp), and the checks that need the built track: the run
// stays on it, the recorded sections lie on it.
void prepare_track(VehiclePrepared& p, const contact::WheelRailPairConfig& pc) {
    const io::VehicleCase& c = p.kase;
    geometry::RailLayout layout;
    layout.gauge_m = pc.gauge_m;
    layout.inclination_rad = pc.rail_inclination_rad;
    p.rails = std::make_unique<geometry::RailGeometry>(*p.track, layout);
    p.track_fe = std::make_unique<models::TrackFeModel>(models::build_track_fe(c.track_structure, *p.rails));
    if (c.simulation.track_model == io::TrackModelOption::Rigid) return;
    const models::TrackFeModel& t = *p.track_fe;
    // [A] 1 m of track beyond the outer wheelsets at both ends of the run: the rail point's element
    // and the rail's bending under a wheel (1/β ≈ 0.8 m) must be on the flexible track.
    for (const models::VehicleWheelset& w : p.model->wheelsets) {
        const double a = w.s0_m, b = w.s0_m + c.simulation.length_m;
        if (a < t.s_begin_m + 1.0 || b > t.s_end_m - 1.0)
            throw InputError(c.file, c.track_structure_line, "track_structure",
                             fmt::format("the flexible track covers s = {:.2f} - {:.2f} m but wheelset {} runs over "
                                         "{:.2f} - {:.2f} m (simulation.start_position, simulation.length): it must stay "
                                         "1 m inside the track (track_structure.start, the types' lengths)",
                                         t.s_begin_m, t.s_end_m, w.name, a, b));
    }
    for (double s : c.track_output.sections_m)
        if (s < t.s_begin_m || s > t.s_end_m)
            throw InputError(c.file, c.track_output.line, "track_output.sections",
                             fmt::format("the section at s = {:.3f} m is off the flexible track (s = {:.2f} - {:.2f} m)", s,
                                         t.s_begin_m, t.s_end_m));
    try {
        models::check_layout_agrees(p.rails->layout(), *p.pair, c.file);
    } catch (const InputError& e) {
        throw InputError(c.file, c.rails.line, "rails." + e.key(), e.what());
    }
}

// The models of a loaded vehicle case (prepare_vehicle).
void build_vehicle_model(VehiclePrepared& p) {
    const io::VehicleCase& c = p.kase;
    p.track = geometry::make_track(c.track);
    const WheelsetConfig& w = c.vehicle.bogie.wheelset;
    contact::WheelRailPairConfig pc = models::wheel_rail_pair_config(w, c.rails.inclination_rad, c.rails.profile_cant_rad);
    pc.gauge_point_depth_m = c.rails.gauge_point_depth_m;
    p.pair = std::make_shared<const contact::WheelRailPair>(
        to_points(io::read_profile(w.wheel_profile_path, true)),
        to_points(io::read_profile(c.rails.profile_path, false, c.rails.csv_units)), pc);
    models::VehicleBuildOptions o;
    o.start_s_m = c.simulation.start_position_m;
    o.speed_mps = c.simulation.speed_mps;
    o.run_length_m = c.simulation.length_m + c.vehicle.bogie_distance + c.vehicle.bogie.wheelbase;
    o.material = material_of(c.wheel_rail);
    // The irregularities of the case under the wheels (models/vehicle.hpp): measured or generated.
    if (c.track.irregularities.type != IrregularityType::None) {
        // The leading wheelset's start: half the bogie distance and half the wheelbase ahead.
        // (1 m further: the fade starts clear of the wheels' contact points.)
        const double lead = c.simulation.start_position_m + 0.5 * (c.vehicle.bogie_distance + c.vehicle.bogie.wheelbase) + 1.0;
        o.irregularities = std::make_shared<const geometry::TrackIrregularities>(
            faded(geometry::make_irregularities(c.track), lead, c.simulation.irregularity_fade_in_m));
        p.irregularity_full_from_m = lead + c.simulation.irregularity_fade_in_m;
    }
    p.model = models::build_vehicle(c.vehicle, p.track, p.pair, o);
    // The EN 14363 window: the case's, or the track every wheelset ran over.
    double first = -1e300, last = 1e300;
    for (const models::VehicleWheelset& ws : p.model->wheelsets) {
        first = std::max(first, ws.s0_m);
        last = std::min(last, ws.s0_m + c.simulation.length_m);
    }
    p.window_from_m = c.analysis.window_given ? c.analysis.from_m : first;
    p.window_to_m = c.analysis.window_given ? c.analysis.to_m : last;
    p.flange_angle_rad = steepest_flange_angle(*p.pair);
    if (c.has_track_structure) prepare_track(p, pc);
}

// The allocator of a vehicle–track run (issue 18; docs/vehicle-track.md "What grew, measured"):
// glibc's mmap threshold held at 256 KiB [A] instead of its dynamic default, which rises to the
// size of every large block freed (up to 32 MB) and then serves those from the heap. Measured on the §18.6 flexible case:
// the moving track section's matrices and factor (0.3–1.1 MB each, rebuilt every 10 m) then left
// the heap fragmented, 7 → 18 MB free in it after 160 m, RSS +0.1 MB per metre with the live heap
// bounded. Above the threshold a block is mapped and returned to the system when freed. Only the
// threshold: the results do not depend on where a block lives. Not for the rigid-track runs, whose
// memory is flat without it (issue 17; with it +0.16 MB at 0.4–5 km). Set by prepare_vehicle,
// for the whole process (its other callers, tests and the co-simulation peer, too: harmless).
void hold_the_mmap_threshold() { mallopt(M_MMAP_THRESHOLD, 256 * 1024); }

// After a block is written: the heap's free pages (the block's channel set, HDF5's buffers)
// returned to the system, so that RSS follows the live heap (malloc_trim(0) releases every free
// page, not only the heap's top, glibc >= 2.8).
void return_free_pages() { malloc_trim(0); }

}  // namespace

VehiclePrepared prepare_vehicle(const std::string& case_path, const std::vector<std::string>& overrides) {
    VehiclePrepared p;
    p.kase = io::load_vehicle_case(case_path, overrides);
    // Before the track's assembly, so that its large temporaries are returned too.
    if (p.kase.simulation.track_model != io::TrackModelOption::Rigid) hold_the_mmap_threshold();
    try {  // errors of the builders carry lines of the case as run: re-pointed at the file (--set)
        build_vehicle_model(p);
    } catch (const InputError& e) {
        io::rethrow_in_case_file(e, case_path, overrides);
    }
    return p;
}

models::VehicleRunOptions vehicle_run_options(const VehiclePrepared& p) {
    const io::VehicleSimulationConfig& s = p.kase.simulation;
    models::VehicleRunOptions o;
    o.distance_m = s.length_m;
    o.output_interval_s = s.output_interval_s;
    o.integrator.rtol = s.rtol;
    o.integrator.max_step = s.max_step_s;
    o.integrator.atol_position = s.atol_position_m;
    o.integrator.atol_velocity = s.atol_velocity_mps;
    // A case with a flexible track (any of the three modes): CVODE's first step is given, as
    // otherwise CVODE estimates it from the first output time, which differs between the
    // standalone run (the output interval) and the co-simulation (the exchange interval); given,
    // modes (a) and (b) take the same steps and agree to round-off (docs/vehicle-track.md).
    // [A] 10 µs, below the exchange intervals used. Rigid-track cases are left as they were.
    if (p.kase.has_track_structure) o.integrator.initial_step = 1e-5;
    // [A] EN 14363 measures the carbody accelerations on the floor above the bogie centres; the
    // floor height is not in the vehicle data: the points are at the carbody's centre-of-mass
    // height, above each bogie centre (x = ±bogie_distance/2).
    if (p.model->carbody >= 0) {
        const double L = 0.5 * p.kase.vehicle.bogie_distance;
        o.sensors.push_back({"carbody_front", p.model->carbody, Eigen::Vector3d(L, 0.0, 0.0)});
        o.sensors.push_back({"carbody_rear", p.model->carbody, Eigen::Vector3d(-L, 0.0, 0.0)});
    }
    return o;
}

std::string vehicle_model_summary(const VehiclePrepared& p) {
    const io::VehicleCase& c = p.kase;
    const VehicleConfig& v = c.vehicle;
    std::string out;
    out += fmt::format("case            {}\n", c.name);
    out += fmt::format("vehicle         {} ({}): carbody {:.0f} kg, 2 bogies {:.0f} kg, 4 wheelsets {:.0f} kg + "
                       "axleboxes {:.0f} kg; {} bodies\n",
                       v.name, v.file, v.carbody.mass, v.bogie.frame.mass, v.bogie.wheelset.body.mass,
                       v.bogie.wheelset.axleboxes.mass, p.model->mb.num_bodies());
    out += fmt::format("track           {}\n", p.track->describe());
    if (const auto& irr = p.model->irregularities) {
        const TrackIrregularitiesConfig& ic = c.track.irregularities;
        std::string what = ic.type == IrregularityType::Measured
                               ? "measured, " + ic.file
                               : fmt::format("{}, seed {}, {:g}-{:g} m, s {:g}-{:g} m", option_name(ic.spectrum), ic.seed,
                                             ic.wavelength_min, ic.wavelength_max, ic.start, ic.start + ic.length);
        std::string rms;
        for (geometry::IrregularityChannel ch : geometry::kIrregularityChannels) {
            const geometry::IrregularityProfile& pr = geometry::channel_of(*irr, ch);
            if (pr.is_zero()) continue;
            const auto [s0, s1] = pr.range();
            rms += fmt::format("{}{} {:.2f}", rms.empty() ? "" : ", ", geometry::channel_name(ch),
                               1e3 * geometry::profile_rms(pr, s0, s1));
        }
        out += fmt::format("irregularities  {} (under the wheels); rms [mm]: {}\n", what, rms);
    } else {
        out += "irregularities  none (design track)\n";
    }
    out += fmt::format("rails           {}, inclination {:.4f} rad (profile data canted {:.4f} rad); gauge {:.1f} mm, "
                       "flange back {:.1f} mm\n",
                       c.rails.profile_path, c.rails.inclination_rad, c.rails.profile_cant_rad,
                       1e3 * v.bogie.wheelset.gauge, 1e3 * v.bogie.wheelset.flange_back);
    out += fmt::format("wheel-rail      mu {:g}, G {:.0f} GPa, nu {:g}; steepest flange angle {:.2f} deg\n",
                       c.wheel_rail.friction, 1e-9 * c.wheel_rail.shear_modulus_Pa, c.wheel_rail.poisson_ratio,
                       p.flange_angle_rad * 180.0 / M_PI);
    const double e = c.wheel_rail.restitution;
    out += fmt::format("contact damping restitution {:g} at {:g} m/s: N = K d^1.5 (1 + chi d'), chi {:.4g} s/m\n", e,
                       c.wheel_rail.restitution_speed_mps, 0.75 * (1.0 - e * e) / c.wheel_rail.restitution_speed_mps);
    models::WheelsetContact wc;
    mbs::MbState at_rest = p.model->initial;  // at rest: the static loads (no creep forces)
    at_rest.v.setZero();
    for (std::size_t k = 0; k < p.model->wheelsets.size(); ++k) {
        p.model->wheelset_contact(at_rest, static_cast<int>(k), wc);
        out += fmt::format("  {} at s = {:8.3f} m: static wheel loads Q0 {:.2f} / {:.2f} kN (left / right)\n",
                           p.model->wheelsets[k].name, p.model->wheelsets[k].s0_m, 1e-3 * wc.left.force_T.z(),
                           1e-3 * wc.right.force_T.z());
    }
    out += fmt::format("run             {:.1f} km/h from s = {:.1f} m over {:.1f} m ({:.2f} s), outputs every {:g} ms\n",
                       3.6 * c.simulation.speed_mps, c.simulation.start_position_m, c.simulation.length_m,
                       c.simulation.length_m / c.simulation.speed_mps, 1e3 * c.simulation.output_interval_s);
    if (p.track_fe) {
        const models::TrackFeModel& t = *p.track_fe;
        const io::VehicleSimulationConfig& sim = c.simulation;
        const long dofs = fem::assemble(t.fe, fem::Matrices::stiffness).n;
        const double ex = sim.exchange_interval_s > 0 ? sim.exchange_interval_s : sim.fe_step_s;
        out += fmt::format("track model     {}{}: flexible track s = {:.2f} - {:.2f} m, {} DOFs ({} nodes, {} beams, {} "
                           "springs), {} sleepers, ends {}\n",
                           mode_name(sim.track_model),
                           sim.track_model == io::TrackModelOption::Rigid ? " (track_structure not used)" : "", t.s_begin_m,
                           t.s_end_m, dofs, t.fe.nodes.size(), t.fe.beams.size(), t.fe.springs.size(), t.sleepers.size(),
                           option_name(c.track_structure.ends));
        if (sim.track_model != io::TrackModelOption::Rigid)
            out += fmt::format("                FE step {:g} ms (Newmark), exchange interval {:g} ms ({} FE steps), vehicle "
                               "CVODE max step {:g} ms; co-simulation in-process\n",
                               1e3 * sim.fe_step_s, 1e3 * ex, std::lround(ex / sim.fe_step_s),
                               1e3 * std::min(sim.max_step_s, sim.track_model == io::TrackModelOption::Flexible ? sim.fe_step_s : 1e9));
        if (sim.track_model != io::TrackModelOption::Rigid)
            out += fmt::format("                loads {} over the exchange, iteration start {}, active section {}\n",
                               option_name(sim.load_extrapolation), option_name(sim.iteration_start),
                               sim.active_section ? fmt::format("{:g} m beyond the wheels, moved every {:g} m",
                                                                sim.active_section_margin_m, sim.active_section_move_m)
                                                  : std::string("off (the whole track)"));
        for (const models::TrackTypeMesh& m : t.types) {
            const TrackStructureConfig& ts = c.track_structure;
            const SleeperConfig& sc = ts.sleepers[static_cast<std::size_t>(m.sleeper)];
            out += fmt::format("  type {:<10} s = {:8.2f} - {:8.2f} m: rail {}, sleepers {} ({} at {:.4f} m), foundation {}\n",
                               m.name, m.s_begin_m, m.s_end_m, ts.rails[static_cast<std::size_t>(m.rail)].name, sc.name,
                               m.sleepers, m.spacing_m, ts.foundations[static_cast<std::size_t>(m.foundation)].name);
            if (sc.model == SleeperModel::Beam)  // the first sleeper of the type as built
                for (const models::SleeperMesh& sl : t.sleepers)
                    if (sl.s_m >= m.s_begin_m && sl.s_m < m.s_end_m) {
                        out += fmt::format("    sleepers {}: beams, {:.3f} m long, {} beams, {:.1f} kg, rail seats {:.4f} m apart, "
                                           "ballast and rocking springs at {} nodes\n",
                                           sc.name, sc.beam.length, sl.beams.size(), sc.mass,
                                           2.0 * sl.beam_eta_m[static_cast<std::size_t>(
                                                     std::find(sl.beam_nodes.begin(), sl.beam_nodes.end(), sl.node[0]) -
                                                     sl.beam_nodes.begin())],
                                           sl.beam_nodes.size());
                        break;
                    }
        }
        if (!c.track_output.sections_m.empty()) {
            std::string secs;
            for (double x : c.track_output.sections_m) secs += fmt::format("{}{:.2f}", secs.empty() ? "" : ", ", x);
            out += fmt::format("  track sections recorded at s = {} m\n", secs);
        }
    }
    out += fmt::format("EN 14363        window {:.1f} - {:.1f} m ({}), {}, {}\n", p.window_from_m, p.window_to_m,
                       c.analysis.window_given ? "analysis.window" : "the track every wheelset runs over",
                       std::string(option_names(c.analysis.kind)[static_cast<std::size_t>(c.analysis.kind)]),
                       std::string(option_names(c.analysis.statistic)[static_cast<std::size_t>(c.analysis.statistic)]));
    return out;
}

models::VehicleTrackOptions vehicle_track_options(const VehiclePrepared& p) {
    const io::VehicleSimulationConfig& s = p.kase.simulation;
    const models::VehicleRunOptions ro = vehicle_run_options(p);
    models::VehicleTrackOptions o;
    o.mode = s.track_model == io::TrackModelOption::Flexible ? models::VehicleTrackMode::Flexible
                                                              : models::VehicleTrackMode::RigidCosim;
    o.duration_s = s.length_m / s.speed_mps;
    o.fe_step_s = s.fe_step_s;
    o.exchange_every = s.exchange_interval_s > 0 ? std::lround(s.exchange_interval_s / s.fe_step_s) : 1;
    o.record_every = std::lround(s.output_interval_s / (s.fe_step_s * static_cast<double>(o.exchange_every)));
    o.integrator = ro.integrator;
    o.sensors = ro.sensors;
    o.lift_gap_m = ro.lift_gap_m;
    o.climb_margin_m = ro.climb_margin_m;
    o.sections_m = p.kase.track_output.sections_m;
    o.extrapolate_loads = s.load_extrapolation == io::LoadExtrapolationOption::Linear;
    o.extrapolated_start = s.iteration_start == io::IterationStartOption::Extrapolated;
    o.active_margin_m = s.active_section ? s.active_section_margin_m : 0.0;  // 0: the whole track
    o.active_hysteresis_m = s.active_section_move_m;
    return o;
}

namespace {
// A channel's series by path; a logic error if the run did not record it.
const post::SeriesSource& channel_series(const SeriesLookup& ch, const std::string& path) {
    const post::SeriesSource* x = ch(path);
    if (!x) throw std::logic_error("vehicle run: no channel " + path);
    return *x;
}
double last_of(const post::SeriesSource& x) {
    if (x.size() == 0) return 0.0;
    double v = 0.0;
    x.read(x.size() - 1, std::span<double>(&v, 1));
    return v;
}
// The channels of a run held in memory (not streamed), as series.
struct InMemoryChannels {
    WheelsetChannelSet ch;
    ChannelSet set;
    std::vector<std::unique_ptr<post::VectorSeries>> views;
    InMemoryChannels(const VehiclePrepared& p, const models::VehicleRunResult& r, const models::VehicleTrackResult* track = nullptr)
        : ch(wheelset_channels(*p.model, r)), set(vehicle_channels(p, r, ch, track)) {
        for (ChannelId id = 0; id < set.size(); ++id) views.push_back(std::make_unique<post::VectorSeries>(set.data(id)));
    }
    SeriesLookup lookup() const {
        return [this](const std::string& path) -> const post::SeriesSource* {
            const auto id = set.find(path);
            return id ? views[*id].get() : nullptr;
        };
    }
};
}  // namespace

io::VehicleTrackSummary track_summary(const VehiclePrepared& p, const models::VehicleTrackResult& r, const SeriesLookup& chs) {
    const io::VehicleSimulationConfig& sim = p.kase.simulation;
    const models::TrackFeModel& t = *p.track_fe;
    io::VehicleTrackSummary s;
    s.present = true;
    s.mode = mode_name(sim.track_model);
    s.cosim = "in-process";
    s.dofs = r.track_dofs;
    s.fe_step_s = sim.fe_step_s;
    s.exchange_interval_s = sim.exchange_interval_s > 0 ? sim.exchange_interval_s : sim.fe_step_s;
    s.load_extrapolation = io::option_names(sim.load_extrapolation)[static_cast<std::size_t>(sim.load_extrapolation)];
    s.iteration_start = io::option_names(sim.iteration_start)[static_cast<std::size_t>(sim.iteration_start)];
    s.active_section = sim.active_section;
    s.active_section_margin_m = sim.active_section_margin_m;
    s.active_section_move_m = sim.active_section_move_m;
    s.active_dofs = r.track_active_dofs;
    s.active_sections_built = r.track_sections;
    s.s_begin_m = t.s_begin_m;
    s.s_end_m = t.s_end_m;
    s.length_m = t.s_end_m - t.s_begin_m;
    for (const models::TrackTypeMesh& m : t.types) s.types.push_back(m.name);
    s.start_lowering_m = r.start_lowering_m;
    s.steps = r.loop.steps;
    s.unconverged_steps = r.loop.unconverged_steps;
    s.iterations = r.loop.iterations;
    s.max_iterations_used = r.loop.max_iterations_used;
    s.track_solves = r.track_solves;
    // The peaks under the wheels and at the sections, read from the channels (in memory, or a
    // streamed run's results.h5) in order: the first of equal peaks is kept, as before.
    post::SeriesCursor t_s(channel_series(chs, "vehicle/time"));
    for (std::size_t k = 0; k < r.under_wheels.size(); ++k) {
        const std::string& w = r.records.wheelsets[k].name;
        post::SeriesCursor s_m(channel_series(chs, "vehicle/wheelsets/" + w + "/s"));
        for (int side = 0; side < 2; ++side) {
            const std::string g = "track/under_wheels/" + w + "/" + (side == 0 ? "left" : "right") + "/";
            post::SeriesCursor defl(channel_series(chs, g + "rail_deflection")), pad(channel_series(chs, g + "pad_force")),
                ballast(channel_series(chs, g + "ballast_force"));
            auto where = [&](std::size_t i) {
                return fmt::format("{} {} at s = {:.2f} m, t = {:.3f} s", w, side == 0 ? "left" : "right", s_m.at(i), t_s.at(i));
            };
            for (std::size_t i = 0; i < defl.size(); ++i) {
                if (const double x = defl.at(i); x > s.max_rail_deflection_m) {
                    s.max_rail_deflection_m = x;
                    s.max_rail_deflection_where = where(i);
                }
                if (const double x = pad.at(i); x > s.max_pad_force_N) {
                    s.max_pad_force_N = x;
                    s.max_pad_force_where = where(i);
                }
                if (const double x = ballast.at(i); x > s.max_ballast_force_N) {
                    s.max_ballast_force_N = x;
                    s.max_ballast_force_where = where(i);
                }
            }
        }
    }
    for (std::size_t k = 0; k < r.sections.size(); ++k) {
        const models::TrackSectionRecord& sec = r.sections[k];
        io::VehicleTrackSectionSummary x;
        x.s_m = sec.s_m;
        x.sleeper_s_m = sec.sleeper_s_m;
        for (const char* side : {"left", "right"}) {
            const std::string g = "track/sections/" + std::to_string(k) + "/" + side + "/";
            post::SeriesCursor z(channel_series(chs, g + "rail_vertical")), pad(channel_series(chs, g + "pad_force")),
                ballast(channel_series(chs, g + "ballast_force"));
            for (std::size_t i = 0; i < z.size(); ++i) x.max_rail_deflection_m = std::max(x.max_rail_deflection_m, -z.at(i));
            for (std::size_t i = 0; i < pad.size(); ++i) x.max_pad_force_N = std::max(x.max_pad_force_N, pad.at(i));
            for (std::size_t i = 0; i < ballast.size(); ++i) x.max_ballast_force_N = std::max(x.max_ballast_force_N, ballast.at(i));
        }
        s.sections.push_back(x);
    }
    return s;
}


io::VehicleTrackSummary track_summary(const VehiclePrepared& p, const models::VehicleTrackResult& r) {
    const InMemoryChannels m(p, r.records, &r);
    return track_summary(p, r, m.lookup());
}

io::VehicleSummary assess_vehicle_run(const VehiclePrepared& p, const models::VehicleRunResult& r) {
    const InMemoryChannels m(p, r);
    return assess_vehicle_run(p, r, m.lookup());
}

std::vector<io::Warning> vehicle_warnings(const VehiclePrepared& p, const models::VehicleRunResult& r,
                                          const io::VehicleSummary& s) {
    const InMemoryChannels m(p, r);
    return vehicle_warnings(p, r, s, m.lookup());
}

// Longer than 150 lines: the summary's fields in the order of summary.json, then the assessment's
// input wheelset by wheelset; splitting it would pass the half-built summary around.
io::VehicleSummary assess_vehicle_run(const VehiclePrepared& p, const models::VehicleRunResult& r, const SeriesLookup& chs) {
    const io::VehicleCase& c = p.kase;
    io::VehicleSummary s;
    s.case_name = c.name;
    s.case_file = c.file;
    s.case_sha256 = io::sha256_hex(c.text);
    s.version = RAILCOSIM_VERSION;
    s.commit = build_commit_id();
    s.vehicle_name = c.vehicle.name;
    s.speed_kmh = 3.6 * c.simulation.speed_mps;
    s.start_position_m = c.simulation.start_position_m;
    s.length_m = c.simulation.length_m;
    s.distance_run_m = last_of(channel_series(chs, "vehicle/distance"));
    s.complete = r.complete;
    s.stop_reason = r.stop_reason;
    s.interrupted = r.interrupted_by != 0;
    s.window_from_m = p.window_from_m;
    s.window_to_m = p.window_to_m;
    s.flange_angle_rad = p.flange_angle_rad;
    s.flange_angle_source = "steepest slope of the wheel profile's meridian (its flange), contact/wheel_rail_profile";
    s.wear_number_terms = c.wheel_rail.creep_model == io::WheelRailCreepModel::Polach
                              ? "Fx*xi_x + Fy*xi_y (Polach gives no spin moment: no spin term)"
                              : "Fx*xi_x + Fy*xi_y + Mz*phi where the creep model gives a spin moment";
    s.acceleration_filter = "band-pass 0.4-10 Hz: zero-phase Butterworth low-passes LP10 - LP0.4, order 4 each "
                            "(EN 14363 via gensys.se UIC 518 table)";
    // The track over the window, every metre: the smallest radius and the largest cant.
    s.min_curve_radius_m = 1e30;
    for (double x = p.window_from_m; x <= p.window_to_m + 1e-9; x += 1.0) {
        const geometry::TrackFrame f = p.track->frame(x);
        if (std::abs(f.curvature) > 1e-12) s.min_curve_radius_m = std::min(s.min_curve_radius_m, 1.0 / std::abs(f.curvature));
        s.max_cant_rad = std::max(s.max_cant_rad, std::abs(f.cant_rad));
    }

    // The static wheel loads (the model at rest: no samples needed).
    models::VehicleRunResult names;
    for (const models::WheelsetRecord& w : r.wheelsets) names.wheelsets.push_back(models::WheelsetRecord{w.name, {}, {}, {}, {}, {}, {}, {}});
    const WheelsetChannelSet ch = wheelset_channels(*p.model, names);
    post::En14363Input in;
    in.speed_mps = c.simulation.speed_mps;
    in.kind = c.analysis.kind == io::VehicleKindOption::Freight ? post::VehicleKind::Freight : post::VehicleKind::Passenger;
    in.statistic = c.analysis.statistic == io::StatisticOption::Maximum ? post::Statistic::Maximum : post::Statistic::Percentile;
    in.min_curve_radius_m = s.min_curve_radius_m;
    in.flange_angle_rad = p.flange_angle_rad;
    in.flange_friction = c.analysis.flange_friction;
    // Y/Q of the 20 Hz low-passed Y and Q (post/en14363.hpp, yq_lowpass): a wheel jumping between
    // its tread contacts rings on its Hertz springs and leaves the rail for single samples
    // (docs/vehicle.md "EN 14363"); the filter, within the standard's "≥ 20 Hz", keeps that out.
    in.yq_lowpass = true;
    in.window_given = true;
    in.window_from_m = p.window_from_m;
    in.window_to_m = p.window_to_m;
    std::vector<post::WheelsetSeries> wss;
    for (std::size_t k = 0; k < r.wheelsets.size(); ++k) {
        const std::string& name = r.wheelsets[k].name;
        const std::string g = "vehicle/wheelsets/" + name + "/";
        const WheelsetChannelSet::Wheelset& d = ch.wheelsets[k];
        post::WheelsetSeries wc;
        wc.name = name;
        wc.s_m = &channel_series(chs, g + "s");
        wc.left = {&channel_series(chs, g + "left/Y"), &channel_series(chs, g + "left/Q"), d.Q0_left_N, nullptr, nullptr};
        wc.right = {&channel_series(chs, g + "right/Y"), &channel_series(chs, g + "right/Q"), d.Q0_right_N, nullptr, nullptr};
        wc.sum_Y_N = &channel_series(chs, g + "sum_Y");
        wc.P0_N = d.Q0_left_N + d.Q0_right_N;
        wss.push_back(wc);
        // Informative extremes over the window.
        io::VehicleWheelsetSummary ws;
        ws.name = name;
        ws.Q0_left_N = d.Q0_left_N;
        ws.Q0_right_N = d.Q0_right_N;
        long n = 0;
        post::SeriesCursor s_m(*wc.s_m), y(channel_series(chs, g + "lateral")), yaw(channel_series(chs, g + "angle_of_attack")),
            sy(*wc.sum_Y_N), ql(*wc.left.Q_N), qr(*wc.right.Q_N), wl(channel_series(chs, g + "left/wear_number")),
            wr(channel_series(chs, g + "right/wear_number"));
        for (std::size_t i = 0; i < s_m.size(); ++i) {
            if (s_m.at(i) < p.window_from_m - 1e-9 || s_m.at(i) > p.window_to_m + 1e-9) continue;
            ++n;
            ws.max_abs_lateral_m = std::max(ws.max_abs_lateral_m, std::abs(y.at(i)));
            ws.max_abs_angle_of_attack_rad = std::max(ws.max_abs_angle_of_attack_rad, std::abs(yaw.at(i)));
            ws.max_abs_sum_Y_N = std::max(ws.max_abs_sum_Y_N, std::abs(sy.at(i)));
            ws.mean_Q_left_N += ql.at(i);
            ws.mean_Q_right_N += qr.at(i);
            ws.max_wear_number_left_N = std::max(ws.max_wear_number_left_N, wl.at(i));
            ws.max_wear_number_right_N = std::max(ws.max_wear_number_right_N, wr.at(i));
            ws.mean_wear_number_left_N += wl.at(i);
            ws.mean_wear_number_right_N += wr.at(i);
        }
        if (n > 0)
            for (double* x : {&ws.mean_Q_left_N, &ws.mean_Q_right_N, &ws.mean_wear_number_left_N, &ws.mean_wear_number_right_N})
                *x /= static_cast<double>(n);
        s.wheelsets.push_back(ws);
    }
    s.en14363 = post::assess_en14363(in, wss);
    // Carbody accelerations: band-passed over the whole record, statistics over the window (by the
    // driven body's position); none when the run did not cover the window.
    const post::SeriesSource& track_s = channel_series(chs, "vehicle/track/s");
    const bool covered = track_s.size() > 0 && r.complete;
    for (std::size_t k = 0; k < r.sensors.size(); ++k) {
        io::VehicleSensorSummary a;
        a.name = r.sensors[k].name;
        if (covered) {
            // The window's samples: a run of consecutive outputs (the track position increases).
            post::SeriesCursor ts(track_s);
            std::size_t i0 = 0, i1 = 0;
            bool any = false;
            for (std::size_t i = 0; i < ts.size(); ++i)
                if (ts.at(i) >= p.window_from_m - 1e-9 && ts.at(i) <= p.window_to_m + 1e-9) {
                    if (!any) i0 = i;
                    any = true;
                    i1 = i + 1;
                }
            const std::string g = "vehicle/accelerometers/" + a.name + "/";
            const post::SliceSeries yw(channel_series(chs, g + "lateral_filtered"), i0, i1 - i0),
                zw(channel_series(chs, g + "vertical_filtered"), i0, i1 - i0);
            a.lateral = post::acceleration_statistics(yw);
            a.vertical = post::acceleration_statistics(zw);
        }
        s.sensors.push_back(a);
    }
    s.cpu_s = r.cpu_s;
    s.simulated_s = last_of(channel_series(chs, "vehicle/time"));
    s.steps = r.stats.steps;
    s.rhs_evals = r.stats.rhs_evals;
    s.jac_evals = r.stats.jac_evals;
    return s;
}

namespace {
// A warning: on standard error at once (also with -q: it silences progress, not warnings) and kept
// for summary.json, as the pantograph runs do (app/pipeline.cpp).
void warn(std::vector<io::Warning>& out, const char* code, std::string message) {
    std::fprintf(stderr, "railcosim: warning: %s\n", message.c_str());
    out.push_back({code, std::move(message)});
}
}  // namespace

// The warnings of a vehicle run (codes in docs/user-guide.md "Warnings of a vehicle run"): what a
// reader of the EN 14363 table must know to trust it.
std::vector<io::Warning> vehicle_warnings(const VehiclePrepared& p, const models::VehicleRunResult& r,
                                          const io::VehicleSummary& s, const SeriesLookup& chs) {
    std::vector<io::Warning> w;
    const io::VehicleCase& c = p.kase;
    if (!r.complete && r.interrupted_by == 0)
        warn(w, "run_incomplete",
             fmt::format("the run stopped after {:.1f} m of {:.1f} m: {}; the results so far are kept, marked "
                         "incomplete",
                         s.distance_run_m, s.length_m, r.stop_reason.empty() ? "no reason given" : r.stop_reason));
    if (c.wheel_rail.restitution >= 1.0)
        warn(w, "contact_undamped",
             "wheel_rail.restitution is 1 (no contact damping): on the rigid track nothing damps the wheelsets' "
             "bounce on their Hertz springs (~200 Hz); Q rings and single samples may reach 0");
    if (p.window_from_m < p.irregularity_full_from_m - 1e-9)
        warn(w, "window_in_fade_in",
             fmt::format("the analysis window opens at {:.1f} m, before the irregularities reach their full size at "
                         "{:.1f} m (simulation.irregularity_fade_in): the first {:.1f} m of the window see a smaller "
                         "track excitation; give analysis.window a later start",
                         p.window_from_m, p.irregularity_full_from_m, p.irregularity_full_from_m - p.window_from_m));
    // Raw Q ≤ 0 in the window: the wheel leaves the rail (Y/Q undefined there).
    for (const models::WheelsetRecord& ws : r.wheelsets)
        for (int side = 0; side < 2; ++side) {
            const std::string g = "vehicle/wheelsets/" + ws.name + "/";
            post::SeriesCursor s_m(channel_series(chs, g + "s")), Q(channel_series(chs, g + (side == 0 ? "left/Q" : "right/Q")));
            long n = 0, lifted = 0;
            double first = 0.0;
            for (std::size_t i = 0; i < s_m.size() && i < Q.size(); ++i) {
                if (s_m.at(i) < p.window_from_m - 1e-9 || s_m.at(i) > p.window_to_m + 1e-9) continue;
                ++n;
                if (!(Q.at(i) > 0.0) && lifted++ == 0) first = s_m.at(i);
            }
            if (lifted > 0)
                warn(w, "wheel_lift",
                     fmt::format("wheelset {} {} wheel: Q <= 0 in {} of {} samples of the window (first at {:.2f} m): "
                                 "the wheel leaves the rail",
                                 ws.name, side == 0 ? "left" : "right", lifted, n, first));
        }
    for (const post::En14363Quantity& q : s.en14363.quantities)
        if (!q.assessed && !q.informative)
            warn(w, "en14363_not_assessed", fmt::format("EN 14363 {} not assessed: {}", q.quantity, q.reason));
    return w;
}

std::string vehicle_statistics_table(const io::VehicleSummary& s) {
    std::string out = fmt::format("vehicle {}  {:.1f} km/h  window {:.1f}-{:.1f} m  ({})\n", s.vehicle_name, s.speed_kmh,
                                  s.window_from_m, s.window_to_m, s.complete ? "complete" : "INCOMPLETE");
    for (const post::En14363Quantity& q : s.en14363.quantities) {
        const bool force = q.quantity.find("guiding") != std::string::npos || q.quantity.find("force Q") != std::string::npos;
        const double k = force ? 1e-3 : 1.0;
        const char* u = force ? "kN" : "";
        if (!q.assessed) {
            out += fmt::format("  EN 14363 {:<36} not assessed: {}\n", q.quantity, q.reason);
            continue;
        }
        out += fmt::format("  EN 14363 {:<36} {:9.3f} {:<2}  limit {:8.3f} {:<2}  {} ({}, at {:.1f} m){}\n", q.quantity,
                           k * q.value, u, k * q.limit, u,
                           q.informative ? (q.pass ? "below" : "ABOVE") : (q.pass ? "pass" : "FAIL"), q.where,
                           q.position_m, q.informative ? " [informative]" : "");
    }
    out += fmt::format("  EN 14363 verdict: {}\n",
                       !s.en14363.complete ? "not assessed" : s.en14363.pass ? "pass" : "FAIL");
    for (const io::VehicleSensorSummary& a : s.sensors)
        if (a.lateral.samples > 0)
            out += fmt::format("  {} acceleration 0.4-10 Hz: lateral rms {:.3f}, peak {:.3f} m/s2; vertical rms {:.3f}, "
                               "peak {:.3f} m/s2\n",
                               a.name, a.lateral.rms_m_s2, a.lateral.peak_m_s2, a.vertical.rms_m_s2, a.vertical.peak_m_s2);
    out += fmt::format("  {:.2f} s CPU for {:.2f} s simulated ({:.2f} s per simulated s)\n", s.cpu_s, s.simulated_s,
                       s.simulated_s > 0 ? s.cpu_s / s.simulated_s : 0.0);
    return out;
}

// Outputs per streamed block [A]: 1 024 outputs (2 s at 2 ms) of vehicle A's ~330 channels is
// ~2.7 MB of records (and as much again for the block's channel set): a bounded size, large
// enough that a block's HDF5 writes (one chunk per dataset) cost little.
constexpr std::size_t kStreamBlockOutputs = 1024;
// A vehicle–track run's block [A]: 128 outputs (0.26 s at the 2 ms default, ~0.35 MB of records
// for the §18.6 case's 331 channels, as much for the block's channel set) so that the stream's
// fixed memory (its open datasets, ~3 MB of HDF5 structures, created with the first block) is
// reached within the first metres and the run's peak does not step up with the blocks of a longer
// run. A block's writes cost ~330 dataset appends, < 0.1 % of the run's CPU (docs/vehicle-track.md
// "Memory").
constexpr std::size_t kTrackStreamBlockOutputs = 128;

io::VehicleSummary run_vehicle_case(const std::string& case_path, const std::string& out_dir, const RunOptions& options) {
    io::ensure_output_directory(out_dir);
    const VehiclePrepared prep = [&] {
        const ImmediateStopSignals stop_now;  // nothing written yet: Ctrl-C ends the process at once
        return prepare_vehicle(case_path, options.overrides);
    }();
    remove_vehicle_outputs(out_dir);
    if (options.verbose) std::fputs(vehicle_model_summary(prep).c_str(), stderr);
    Progress progress(fmt::format("run {}", std::filesystem::path(case_path).filename().string()),
                      options.quiet ? Progress::Mode::Quiet : Progress::Mode::Auto);
    const io::VehicleSimulationConfig& sim = prep.kase.simulation;
    const bool cosim = sim.track_model != io::TrackModelOption::Rigid;
    const CosimMode transport = options.cosim ? *options.cosim : sim.cosim;
    if (transport == CosimMode::Processes && !cosim)
        throw InputError(case_path, sim.track_model_line, options.cosim ? "--cosim" : "simulation.cosim",
                         "a vehicle on rigid track runs in one multibody model, not co-simulated: use --cosim "
                         "in-process, or simulation.track_model rigid-cosim or flexible");
    if (transport == CosimMode::None && cosim)
        throw InputError(case_path, sim.track_model_line, "--cosim",
                         "a vehicle–track run is a co-simulation: --cosim in-process (or leave it out)");
    models::VehicleRunResult run;
    const models::VehicleRunResult* r = &run;
    models::VehicleTrackResult vt;
    // A run streams its records to results.h5 (issue 17: memory flat in the run's length; issue
    // 18: the vehicle–track runs too, their track records with the vehicle's). Not streamed [A]:
    // --animation (its frames are taken from the records in memory).
    std::unique_ptr<VehicleStream> stream;
    if (!options.animation)
        stream = std::make_unique<VehicleStream>(prep, out_dir, cosim ? kTrackStreamBlockOutputs : kStreamBlockOutputs);
    if (cosim) {
        models::VehicleTrackOptions to = vehicle_track_options(prep);
        to.progress = [&](double t, double total) { progress.update(t * sim.speed_mps, total * sim.speed_mps); };
        if (stream) {
            to.block_outputs = kTrackStreamBlockOutputs;
            to.on_block = [&](models::VehicleTrackResult& b) {
                stream->on_block(b.records, &b);
                return_free_pages();
            };
        }
        vt = transport == CosimMode::Processes
                 ? run_vehicle_track_processes(prep, to, case_path, options.overrides)
                 : models::run_vehicle_track(*prep.model, *prep.rails, *prep.track_fe, to);
        r = &vt.records;
        if (stream) stream->finish_records();
    } else {
        models::VehicleRunOptions ro = vehicle_run_options(prep);
        ro.progress = [&](double done, double total) { progress.update(done, total); };
        if (stream) {
            ro.block_outputs = kStreamBlockOutputs;
            ro.on_block = [&](models::VehicleRunResult& b) { stream->on_block(b); };
        }
        run = models::run_vehicle(*prep.model, ro);
        if (stream) stream->finish_records();
    }
    progress.finish();
    const SeriesLookup lookup = [&](const std::string& path) { return stream->series(path); };
    io::VehicleSummary s = stream ? assess_vehicle_run(prep, *r, lookup) : assess_vehicle_run(prep, *r);
    if (cosim) {
        s.track = stream ? track_summary(prep, vt, lookup) : track_summary(prep, vt);
        s.track.cosim = option_name(transport);
    }
    s.overrides = options.overrides;
    s.warnings = stream ? vehicle_warnings(prep, *r, s, lookup) : vehicle_warnings(prep, *r, s);
    if (options.animation) write_vehicle_animation(out_dir, *r);
    if (stream) stream->write(*r, s);
    else write_vehicle_outputs(prep, *r, s, out_dir, cosim ? &vt : nullptr);
    if (options.report) {
        const int rc = generate_vehicle_report(out_dir, options.source_dir, options.quiet);
        if (rc != 0 && stop_signal() != 0)
            throw Interrupted(stop_signal(), "interrupted while writing the report; the other results are complete");
        if (rc != 0)
            throw std::runtime_error(fmt::format("the report could not be written (tools/report_vehicle.py exit status "
                                                 "{}); the other results in {} are complete",
                                                 rc, out_dir));
    }
    if (r->interrupted_by)
        throw Interrupted(r->interrupted_by, r->stop_reason + "; results so far are kept, marked incomplete");
    return s;
}

}  // namespace railcosim::app
