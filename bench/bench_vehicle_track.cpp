// Cost of the vehicle on flexible track against the rigid track (issue 18: "a few times the rigid
// cost"; the thesis reports 57×, §18.6).
//
//   ninja -C build railcosim_bench && ./build/bin/railcosim_bench --benchmark_filter=VehicleTrack
//
// Vehicle A (examples/vehicle/vehicle-a.yaml, S1002 on UIC60 1:40) at 20 m/s for 0.2 s of
// simulated time on a straight 44 m track (the thesis's Table 18.2 pads and ballast, UIC60,
// sleepers 0.6 m apart with 6 rail elements between: tests/models/test_track_data.hpp), each once:
//   BM_VehicleTrackRigidStandalone  mode (a): models::run_vehicle, CVODE max step 2 ms
//   BM_VehicleTrackRigidCosim       mode (b): the track integrated at 1e-4 s, not fed back
//   BM_VehicleTrackFlexible         mode (c): flexible track, FE step 1e-4 s, CVODE max step 1e-4 s
//   BM_VehicleTrackCostRatio        the ratio: the three runs in one benchmark, their CPU
//                                   times (thread CPU) as counters and the ratios flexible / rigid
//                                   standalone and rigid-cosim / rigid standalone, the track's DOFs
//                                   and FE step; and the flexible run with a 0.2 ms exchange of two
//                                   FE steps, its last iterated (`_x02` counters)
//   BM_VehicleTrackActiveMargin/M   the active section's error against the whole track (80 m track,
//                                   margin M m): |ΔQ|/|Q|max, |ΔY|, Δw/w, active DOFs, µs per exchange
//   BM_VehicleTrackStepCost/L/A     the cost of one exchange against the track's length (issue 18:
//                                   "linear in track length, shown at three lengths"): the flexible
//                                   run on an L m track (44 / 88 / 176 m), the active section off
//                                   (A = 0: the whole track integrated) or on (A = 1: the 15 m
//                                   default); CPU per exchange from two runs of 0.02 s and 0.07 s
//                                   (their difference over the difference of their exchanges: the
//                                   start's static solves and factorisation cancel)
//   BM_VehicleTrackMemoryFlat       peak RSS of a whole `railcosim run` (app::run_vehicle_case, the
//                                   records streamed to results.h5) of the §18.6 flexible case
//                                   (examples/vehicle-track/thesis-18-6-flexible.yaml) on straight
//                                   track, 40 m and 120 m, each in a forked process (its ru_maxrss);
//                                   counter MB_per_100m. From 40 m: the first ~30 m still raise the
//                                   peak (the first sections clipped at the track's start, the
//                                   stream's datasets opened), flat after. Straight so that the moving section's matrices
//                                   keep their density (on the case's curve they are denser:
//                                   docs/vehicle-track.md "Memory"). ~30 s CPU.
// The times include each run's start (the track's static solves and factorisation), except StepCost's.
#include <benchmark/benchmark.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "../tests/models/test_track_data.hpp"
#include "app/vehicle_case.hpp"
#include "io/profile_reader.hpp"
#include "io/vehicle_loader.hpp"
#include "models/vehicle_run.hpp"
#include "models/vehicle_track_run.hpp"

namespace {

using namespace railcosim;

constexpr double kV = 20.0, kT = 0.2;

contact::ProfilePoints to_points(const io::RawProfile& r) { return {r.y_m, r.z_m, r.line, r.file, r.is_wheel}; }

struct Fixture {
    VehicleConfig config = io::load_vehicle_file(RAILCOSIM_SOURCE_DIR "/examples/vehicle/vehicle-a.yaml");
    std::shared_ptr<const geometry::StraightTrack> track = std::make_shared<const geometry::StraightTrack>();
    std::shared_ptr<const contact::WheelRailPair> pair;
    std::unique_ptr<geometry::RailGeometry> rails;
    std::unique_ptr<models::TrackFeModel> fe;
    std::unique_ptr<models::VehicleModel> vehicle;
    Fixture() {
        const double cant = std::atan(1.0 / 40.0);
        pair = std::make_shared<const contact::WheelRailPair>(
            to_points(io::read_profile(config.bogie.wheelset.wheel_profile_path, true)),
            to_points(io::read_profile(RAILCOSIM_SOURCE_DIR "/tests/contact/profiles/MBench_UIC60_v3.prr", false)),
            models::wheel_rail_pair_config(config.bogie.wheelset, cant, cant));
        geometry::RailLayout layout;
        layout.gauge_m = config.bogie.wheelset.gauge;
        layout.inclination_rad = cant;
        rails = std::make_unique<geometry::RailGeometry>(*track, layout);
        fe = std::make_unique<models::TrackFeModel>(
            models::build_track_fe(track_test::one_type(44.0, TrackEnd::Absorbing), *rails));
        models::VehicleBuildOptions o;
        o.start_s_m = 20.0;
        o.speed_mps = kV;
        o.run_length_m = kV * kT + 2.0;
        vehicle = models::build_vehicle(config, track, pair, o);
    }
};

Fixture& fixture() {
    static Fixture f;
    return f;
}

// The options of each mode's run, the same in the single-mode benchmarks and in the cost ratio.
models::VehicleRunOptions rigid_options() {
    models::VehicleRunOptions o;
    o.duration_s = kT;
    o.output_interval_s = 1e-3;
    return o;
}

models::VehicleTrackOptions track_options(models::VehicleTrackMode mode) {
    models::VehicleTrackOptions o;
    o.mode = mode;
    o.duration_s = kT;
    return o;
}

void BM_VehicleTrackRigidStandalone(benchmark::State& state) {
    Fixture& f = fixture();
    for (auto _ : state) {
        const models::VehicleRunResult r = models::run_vehicle(*f.vehicle, rigid_options());
        if (!r.complete) state.SkipWithError(r.stop_reason.c_str());
        state.counters["cvode_steps"] = static_cast<double>(r.stats.steps);
    }
}

void run_mode(benchmark::State& state, models::VehicleTrackMode mode) {
    Fixture& f = fixture();
    for (auto _ : state) {
        const models::VehicleTrackResult r =
            models::run_vehicle_track(*f.vehicle, *f.rails, *f.fe, track_options(mode));
        if (!r.complete) state.SkipWithError(r.stop_reason.c_str());
        state.counters["track_solves"] = static_cast<double>(r.track_solves);
        state.counters["cvode_steps"] = static_cast<double>(r.vehicle.steps);
        state.counters["max_iterations"] = r.loop.max_iterations_used;
    }
}

double thread_cpu_s() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The cost ratio, the three modes measured in the same run (one after the other, each once).
void BM_VehicleTrackCostRatio(benchmark::State& state) {
    Fixture& f = fixture();
    for (auto _ : state) {
        double t0 = thread_cpu_s();
        const models::VehicleRunResult a = models::run_vehicle(*f.vehicle, rigid_options());
        const double cpu_rigid = thread_cpu_s() - t0;
        t0 = thread_cpu_s();
        const models::VehicleTrackResult b =
            models::run_vehicle_track(*f.vehicle, *f.rails, *f.fe, track_options(models::VehicleTrackMode::RigidCosim));
        const double cpu_cosim = thread_cpu_s() - t0;
        const models::VehicleTrackOptions o = track_options(models::VehicleTrackMode::Flexible);
        t0 = thread_cpu_s();
        const models::VehicleTrackResult c = models::run_vehicle_track(*f.vehicle, *f.rails, *f.fe, o);
        const double cpu_flexible = thread_cpu_s() - t0;
        // The 0.2 ms exchange of two FE steps, only the last iterated (VehicleTrackOptions::
        // iterate_last_substep; not the default: 0.3 ms is unstable, docs/vehicle-track.md "Exchange interval").
        models::VehicleTrackOptions o2 = o;
        o2.exchange_every = 2;
        t0 = thread_cpu_s();
        const models::VehicleTrackResult c2 = models::run_vehicle_track(*f.vehicle, *f.rails, *f.fe, o2);
        const double cpu_flexible2 = thread_cpu_s() - t0;
        // The flexible run with the iterations after the first on influence columns
        // (VehicleTrackOptions::influence_iterations; not the default: dearer here, docs/vehicle-track.md "Cost").
        models::VehicleTrackOptions o3 = o;
        o3.influence_iterations = true;
        t0 = thread_cpu_s();
        const models::VehicleTrackResult c3 = models::run_vehicle_track(*f.vehicle, *f.rails, *f.fe, o3);
        const double cpu_flexible3 = thread_cpu_s() - t0;
        state.counters["cpu_flexible_influence_s"] = cpu_flexible3;
        state.counters["flexible_influence_over_rigid"] = cpu_flexible3 / cpu_rigid;
        state.counters["flex_influence_solves"] = static_cast<double>(c3.track_solves);
        state.counters["flex_influence_columns"] = static_cast<double>(c3.track_influence_columns);
        if (!a.complete || !b.complete || !c.complete || !c2.complete || !c3.complete) state.SkipWithError("a run stopped");
        state.counters["cpu_flexible_x02_s"] = cpu_flexible2;
        state.counters["flexible_x02_over_rigid"] = cpu_flexible2 / cpu_rigid;
        state.counters["flex_x02_solves"] = static_cast<double>(c2.track_solves);
        state.counters["cpu_rigid_s"] = cpu_rigid;
        state.counters["cpu_rigid_cosim_s"] = cpu_cosim;
        state.counters["cpu_flexible_s"] = cpu_flexible;
        state.counters["cosim_over_rigid"] = cpu_cosim / cpu_rigid;
        state.counters["flexible_over_rigid"] = cpu_flexible / cpu_rigid;
        state.counters["track_dofs"] = static_cast<double>(c.track_dofs);
        state.counters["fe_step_ms"] = 1e3 * o.fe_step_s;
        state.counters["flex_solves"] = static_cast<double>(c.track_solves);
        state.counters["flex_exchanges"] = static_cast<double>(c.loop.steps);
        state.counters["flex_cvode_steps"] = static_cast<double>(c.vehicle.steps);
    }
}

// A flexible track of `length_m` under vehicle A (as the fixture's, from s = 0; the vehicle at 20 m).
const models::TrackFeModel& track_of_length(double length_m) {
    static std::map<long, std::unique_ptr<models::TrackFeModel>> cache;
    std::unique_ptr<models::TrackFeModel>& t = cache[std::lround(length_m)];
    if (!t)
        t = std::make_unique<models::TrackFeModel>(
            models::build_track_fe(track_test::one_type(length_m, TrackEnd::Absorbing), *fixture().rails));
    return *t;
}

void BM_VehicleTrackStepCost(benchmark::State& state) {
    Fixture& f = fixture();
    const double length = static_cast<double>(state.range(0));
    const bool active = state.range(1) != 0;
    const models::TrackFeModel& fe = track_of_length(length);
    for (auto _ : state) {
        double cpu[2] = {0, 0};
        long steps[2] = {0, 0}, dofs = 0, active_dofs = 0;
        const double T[2] = {0.02, 0.07};
        for (int i = 0; i < 2; ++i) {
            models::VehicleTrackOptions o = track_options(models::VehicleTrackMode::Flexible);
            o.duration_s = T[i];
            o.active_margin_m = active ? models::VehicleTrackOptions{}.active_margin_m : 0.0;
            const double t0 = thread_cpu_s();
            const models::VehicleTrackResult r = models::run_vehicle_track(*f.vehicle, *f.rails, fe, o);
            cpu[i] = thread_cpu_s() - t0;
            steps[i] = r.loop.steps;
            dofs = r.track_dofs;
            active_dofs = r.track_active_dofs;
            if (!r.complete) state.SkipWithError(r.stop_reason.c_str());
        }
        state.counters["track_m"] = length;
        state.counters["track_dofs"] = static_cast<double>(dofs);
        state.counters["active_dofs"] = static_cast<double>(active_dofs);
        state.counters["cpu_per_exchange_ms"] = 1e3 * (cpu[1] - cpu[0]) / static_cast<double>(steps[1] - steps[0]);
        state.counters["cpu_start_s"] = cpu[0] - (cpu[1] - cpu[0]) / static_cast<double>(steps[1] - steps[0]) * static_cast<double>(steps[0]);
    }
}

// The active section's margin against its error (issue 18: "a moving track section that follows
// the vehicle (state its error against the full track)"): the cost ratio's flexible run on an 80 m
// track with the section `margin` m beyond the outer wheels (moved every 10 m, the default) against
// the whole track; counters: the largest |ΔQ| and |ΔY| of any wheel at the 1 ms records over
// |Q|max, the rail deflection's under the wheels over its largest, the active DOFs, CPU per
// exchange (thread CPU of the run / exchanges).
void BM_VehicleTrackActiveMargin(benchmark::State& state) {
    Fixture& f = fixture();
    const models::TrackFeModel& fe = track_of_length(80.0);
    auto run = [&](double margin) {
        models::VehicleTrackOptions o = track_options(models::VehicleTrackMode::Flexible);
        o.active_margin_m = margin;
        const double t0 = thread_cpu_s();
        models::VehicleTrackResult r = models::run_vehicle_track(*f.vehicle, *f.rails, fe, o);
        r.cpu_s = thread_cpu_s() - t0;
        if (!r.complete) state.SkipWithError(r.stop_reason.c_str());
        return r;
    };
    static const models::VehicleTrackResult full = run(0.0);
    for (auto _ : state) {
        const models::VehicleTrackResult part = run(static_cast<double>(state.range(0)));
        double dQ = 0, dY = 0, dw = 0, Qmax = 0, wmax = 0;
        for (std::size_t k = 0; k < full.wheelsets.size(); ++k)
            for (std::size_t i = 0; i < std::min(full.t_s.size(), part.t_s.size()); ++i)
                for (int side = 0; side < 2; ++side) {
                    const auto& a = side == 0 ? full.wheelsets[k].left : full.wheelsets[k].right;
                    const auto& b = side == 0 ? part.wheelsets[k].left : part.wheelsets[k].right;
                    dQ = std::max(dQ, std::abs(a.Q_N[i] - b.Q_N[i]));
                    dY = std::max(dY, std::abs(a.Y_N[i] - b.Y_N[i]));
                    dw = std::max(dw, std::abs(a.rail_deflection_m[i] - b.rail_deflection_m[i]));
                    Qmax = std::max(Qmax, std::abs(a.Q_N[i]));
                    wmax = std::max(wmax, std::abs(a.rail_deflection_m[i]));
                }
        state.counters["margin_m"] = static_cast<double>(state.range(0));
        state.counters["dQ_over_Qmax"] = dQ / Qmax;
        state.counters["dY_N"] = dY;
        state.counters["dw_over_wmax"] = dw / wmax;
        state.counters["active_dofs"] = static_cast<double>(part.track_active_dofs);
        state.counters["track_dofs"] = static_cast<double>(part.track_dofs);
        state.counters["sections"] = static_cast<double>(part.track_sections);
        state.counters["us_per_exchange"] = 1e6 * part.cpu_s / static_cast<double>(part.loop.steps);
        state.counters["full_us_per_exchange"] = 1e6 * full.cpu_s / static_cast<double>(full.loop.steps);
    }
}

// Peak RSS (MB) of a forked process running the §18.6 flexible case on straight track over
// `length_m`; -1 if the run failed. The child starts from the benchmark's memory, the same for
// every length, so the difference of two lengths is the run's growth.
double flexible_run_peak_rss_mb(double length_m) {
    const std::string dir =
        (std::filesystem::temp_directory_path() / ("railcosim_bench_vtmem_" + std::to_string(::getpid()))).string();
    const pid_t pid = ::fork();
    if (pid < 0) return -1.0;
    if (pid == 0) {
        int rc = 0;
        try {
            app::RunOptions o;
            o.quiet = true;
            o.report = false;
            o.overrides = {"simulation.length=" + std::to_string(length_m) + " m", "analysis.window={ from: 25 m, to: 35 m }",
                           "track.segments=[{ type: straight, length: 500 m }]"};
            app::run_vehicle_case(RAILCOSIM_SOURCE_DIR "/examples/vehicle-track/thesis-18-6-flexible.yaml", dir, o);
        } catch (...) {
            rc = 1;
        }
        std::_Exit(rc);
    }
    int status = 0;
    rusage ru{};
    if (::wait4(pid, &status, 0, &ru) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1.0;
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    return static_cast<double>(ru.ru_maxrss) / 1000.0;  // kB
}

void BM_VehicleTrackMemoryFlat(benchmark::State& state) {
    double short_mb = -1.0, long_mb = -1.0;
    for (auto _ : state) {
        short_mb = flexible_run_peak_rss_mb(40.0);
        long_mb = flexible_run_peak_rss_mb(120.0);
    }
    if (short_mb < 0.0 || long_mb < 0.0) {
        state.SkipWithError("a run of the flexible case failed");
        return;
    }
    state.counters["peak_rss_40m_MB"] = short_mb;
    state.counters["peak_rss_120m_MB"] = long_mb;
    state.counters["MB_per_100m"] = (long_mb - short_mb) / 80.0 * 100.0;
}

void BM_VehicleTrackRigidCosim(benchmark::State& state) { run_mode(state, models::VehicleTrackMode::RigidCosim); }
void BM_VehicleTrackFlexible(benchmark::State& state) { run_mode(state, models::VehicleTrackMode::Flexible); }

}  // namespace

BENCHMARK(BM_VehicleTrackRigidStandalone)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VehicleTrackRigidCosim)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VehicleTrackFlexible)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VehicleTrackCostRatio)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VehicleTrackActiveMargin)->Arg(3)->Arg(5)->Arg(8)->Arg(15)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VehicleTrackMemoryFlat)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_VehicleTrackStepCost)
    ->ArgsProduct({{44, 88, 176}, {0, 1}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
