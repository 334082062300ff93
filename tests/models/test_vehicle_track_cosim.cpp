// Vehicle–track co-simulation (models/vehicle_side, models/wheel_rail_coupling,
// models/vehicle_track_run; issue 18 part 2; docs/vehicle-track.md; thesis §18.5–18.6):
//  - mode (b), the co-simulation with the FE displacements ignored, against mode (a), the
//    standalone multibody run on rigid track: the same to round-off;
//  - mode (c), the flexible track: vehicle A at low speed, the rail deflection under each wheel
//    against the track's static deflection under the wheel loads and against the superposed
//    Winkler lines (Hetényi 1946), the pad and ballast forces against the vehicle's weight;
//  - determinism of a flexible run.
#include "models/vehicle_track_run.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
#include "io/profile_reader.hpp"
#include "io/vehicle_loader.hpp"
#include "models/rail_point.hpp"
#include "models/vehicle_run.hpp"
#include "test_track_data.hpp"

using namespace railcosim;
namespace fs = std::filesystem;
namespace tt = railcosim::track_test;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

const fs::path kSource = fs::path(RAILCOSIM_SOURCE_DIR);

contact::ProfilePoints to_points(const io::RawProfile& r) { return {r.y_m, r.z_m, r.line, r.file, r.is_wheel}; }

// Vehicle A (examples/vehicle/vehicle-a.yaml) with S1002 on UIC60 1:40 (the Manchester files, the
// rail file already canted 1:40), as in tests/models/test_vehicle.cpp.
struct VtCase {
    VehicleConfig config;
    std::shared_ptr<const geometry::StraightTrack> track = std::make_shared<const geometry::StraightTrack>();
    std::shared_ptr<const contact::WheelRailPair> pair;
    std::unique_ptr<geometry::RailGeometry> rails;
    std::unique_ptr<models::TrackFeModel> fe;
    std::unique_ptr<models::VehicleModel> vehicle;
};

// The vehicle centred at `centre_m` on a straight track of `length_m` (UIC60 on the pads, sleepers
// and ballast of thesis Table 18.2, tests/models/test_track_data.hpp), at speed V.
VtCase make_setup(double V, double run_m, double length_m = 44.0, double centre_m = 20.0) {
    VtCase s;
    s.config = io::load_vehicle_file((kSource / "examples" / "vehicle" / "vehicle-a.yaml").string());
    const double cant = std::atan(1.0 / 40.0);
    s.pair = std::make_shared<const contact::WheelRailPair>(
        to_points(io::read_profile(s.config.bogie.wheelset.wheel_profile_path, true)),
        to_points(io::read_profile((kSource / "tests" / "contact" / "profiles" / "MBench_UIC60_v3.prr").string(), false)),
        models::wheel_rail_pair_config(s.config.bogie.wheelset, cant, cant));
    geometry::RailLayout layout;  // standard gauge, UIC60 head, 1:40: the pair's rails
    layout.gauge_m = s.config.bogie.wheelset.gauge;
    layout.inclination_rad = cant;
    s.rails = std::make_unique<geometry::RailGeometry>(*s.track, layout);
    s.fe = std::make_unique<models::TrackFeModel>(models::build_track_fe(tt::one_type(length_m, TrackEnd::Absorbing), *s.rails));
    models::VehicleBuildOptions o;
    o.start_s_m = centre_m;
    o.speed_mps = V;
    o.run_length_m = run_m;
    s.vehicle = models::build_vehicle(s.config, s.track, s.pair, o);
    return s;
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b, std::size_t n) {
    double m = 0.0;
    for (std::size_t i = 0; i < n; ++i) m = std::max(m, std::abs(a[i] - b[i]));
    return m;
}

}  // namespace

// Mode (a) vs mode (b): vehicle A at 20 m/s for 0.3 s. In (b) the contact on rigid rails is a
// function of the vehicle's state alone and is evaluated by the vehicle within CVODE (no
// loads-from-last-step lag: VehicleSide::Interface::RigidOnVehicle), the track is loaded with the
// same forces and integrated but its displacements are not fed back. The two runs take the same
// CVODE steps; (b) asks for an output every FE step (1e-4 s), (a) every 1 ms, and the outputs
// compared are at the same times (to the round-off of the FE time, a sum of steps).
TEST(VehicleTrackCosim, RigidCosimAgreesWithStandalone) {
    const double V = 20.0, T = 0.3;
    VtCase s = make_setup(V, V * T + 2.0);
    models::VehicleRunOptions ra;
    ra.duration_s = T;
    ra.output_interval_s = 1e-3;
    // CVODE estimates its first step from the first output time (cvHin), which differs between the
    // runs (1 ms, 0.1 ms): given, the step sequence is the same whatever the output times.
    ra.integrator.initial_step = 1e-5;
    // The velocity tolerance of the former default, 1e-7 m/s: the bounds below are the round-off
    // of two runs that take the same steps (found at 1e-7: Q 1.2e-7 N of 55 kN). At the default
    // 1e-6 m/s (docs/vehicle.md "Step count") the two modes agree to Q 1.45e-5 N (2.6e-10 of Qmax),
    // y 5.5e-19 m, z 5.6e-17 m: the step control amplifies the round-off more at the looser setting.
    ra.integrator.atol_velocity = 1e-7;
    const models::VehicleRunResult a = models::run_vehicle(*s.vehicle, ra);
    ASSERT_TRUE(a.complete) << a.stop_reason;
    models::VehicleTrackOptions ob;
    ob.mode = models::VehicleTrackMode::RigidCosim;
    ob.duration_s = T;
    ob.fe_step_s = 1e-4;
    ob.record_every = 10;
    ob.integrator = ra.integrator;
    const models::VehicleTrackResult b = models::run_vehicle_track(*s.vehicle, *s.rails, *s.fe, ob);
    ASSERT_TRUE(b.complete) << b.stop_reason;
    ASSERT_EQ(b.t_s.size() + 1, a.t_s.size());  // run_vehicle records t = 0 too
    const std::size_t n = b.t_s.size();
    double dt = 0, dy = 0, dz = 0, dyaw = 0, dQ = 0, dY = 0, Qmax = 0, ymax = 0;
    for (std::size_t k = 0; k < 4; ++k) {
        const models::WheelsetRecord& wa = a.wheelsets[k];
        const models::VehicleTrackWheelsetRecord& wb = b.wheelsets[k];
        std::vector<double> ya(wa.y_m.begin() + 1, wa.y_m.end()), za(wa.z_m.begin() + 1, wa.z_m.end()),
            yawa(wa.yaw_rad.begin() + 1, wa.yaw_rad.end());
        std::vector<double> Qa(wa.left.Q_N.begin() + 1, wa.left.Q_N.end()), Ya(wa.right.Y_N.begin() + 1, wa.right.Y_N.end());
        dy = std::max(dy, max_abs_diff(ya, wb.y_m, n));
        dz = std::max(dz, max_abs_diff(za, wb.z_m, n));
        dyaw = std::max(dyaw, max_abs_diff(yawa, wb.yaw_rad, n));
        dQ = std::max(dQ, max_abs_diff(Qa, wb.left.Q_N, n));
        dY = std::max(dY, max_abs_diff(Ya, wb.right.Y_N, n));
        for (double q : Qa) Qmax = std::max(Qmax, std::abs(q));
        for (double y : ya) ymax = std::max(ymax, std::abs(y));
    }
    for (std::size_t i = 0; i < n; ++i) dt = std::max(dt, std::abs(a.t_s[i + 1] - b.t_s[i]));
    std::printf("[ modes a/b ] %zu outputs: |t_a - t_b| <= %.2e s; largest difference y %.2e m (|y| <= %.2e m), z %.2e m, "
                "yaw %.2e rad, Q %.2e N (of %.0f N), Y %.2e N; projections %ld / %ld; track %ld steps, %ld solves; CPU a %.2f s, b %.2f s\n",
                n, dt, dy, ymax, dz, dyaw, dQ, Qmax, dY, a.stats.projections, b.vehicle.projections, b.loop.steps,
                b.track_solves, a.cpu_s, b.cpu_s);
    // Found: y 5e-21 m, z 6e-17 m, Q 2.6e-7 N of 55 kN (5e-12): the round-off of the output time.
    EXPECT_LT(dt, 1e-12);
    EXPECT_LT(dy, 1e-15);
    EXPECT_LT(dz, 1e-15);
    EXPECT_LT(dyaw, 1e-15);
    EXPECT_LT(dQ, 1e-10 * Qmax);
    EXPECT_LT(dY, 1e-10 * Qmax);
}

// Mode (c): vehicle A at 5 m/s on the flexible straight track (44 m, absorbing ends), 0.4 s from
// the coupled static start. The sleeper-passing frequency is 8 Hz and c_cr ≈ 840 m/s, so the track
// responds quasi-statically: at the end the rail deflection under each wheel is the track's static
// deflection under the eight wheel loads of that instant at the wheels' positions (the track's own
// static solve), and within the discrete-support deviation of the superposed Winkler lines of the
// static wheel loads (Hetényi 1946, k = pad and ballast in series per 0.6 m, EI of UIC60; the
// part-1 test found 0.48 % for upright rails). The vertical pad and ballast forces summed over the
// track carry the vehicle's weight.
TEST(VehicleTrackCosim, FlexibleTrackDeflectionUnderWheels) {
    const double V = 5.0, T = 0.4;
    VtCase s = make_setup(V, V * T + 2.0);
    models::VehicleTrackOptions o;
    o.mode = models::VehicleTrackMode::Flexible;
    o.duration_s = T;
    o.fe_step_s = 1e-4;
    o.record_every = 10;
    const models::VehicleTrackResult r = models::run_vehicle_track(*s.vehicle, *s.rails, *s.fe, o);
    ASSERT_TRUE(r.complete) << r.stop_reason;
    const VehicleConfig& v = s.config;
    const double weight = v.gravity * (v.carbody.mass + 2 * v.bogie.frame.mass +
                                       4 * (v.bogie.wheelset.body.mass + v.bogie.wheelset.axleboxes.mass));
    // The track's static response to the wheel loads of the last record (vertical, at the wheels).
    const models::TrackSubsystem fe(*s.fe, nullptr);
    const models::RailPoints pts(*s.fe, fe.system(), *s.rails);
    VectorXd f = VectorXd::Zero(fe.system().n);
    for (const auto& w : r.wheelsets) {
        pts.add_loads(pts.locate(geometry::RailSide::Left, w.s_m.back()), Vector3d(0, 0, -w.left.Q_N.back()), Vector3d::Zero(), f);
        pts.add_loads(pts.locate(geometry::RailSide::Right, w.s_m.back()), Vector3d(0, 0, -w.right.Q_N.back()), Vector3d::Zero(), f);
    }
    fem::FeState loaded, gravity;
    loaded.d = fe.static_displacement(f);
    gravity.d = fe.static_displacement();
    // Winkler: Q = W/8 on each wheel (the static design loads).
    const TrackStructureConfig tc = tt::one_type(44.0, TrackEnd::Absorbing);
    const double k = tt::support_stiffness(tc.sleepers[0], tc.foundations[0]) / 0.6;
    const double EI = tc.rails[0].young_modulus * tc.rails[0].i_vertical, beta = std::pow(k / (4 * EI), 0.25);
    auto winkler = [&](double x, const std::vector<double>& axles, const std::vector<double>& Q) {
        double w = 0.0;
        for (std::size_t a = 0; a < axles.size(); ++a) {
            const double z = beta * std::abs(x - axles[a]);
            w += Q[a] * beta / (2 * k) * std::exp(-z) * (std::cos(z) + std::sin(z));
        }
        return w;
    };
    std::vector<double> axles, Qw(4, weight / 8);
    for (const auto& w : r.wheelsets) axles.push_back(w.s_m.back());
    double worst_static = 0, worst_winkler = 0, w_max = 0, sumQ = 0, Qmin = 1e30, Qmax = 0;
    for (const auto& w : r.wheelsets)
        for (int side = 0; side < 2; ++side) {
            const models::VehicleTrackWheelRecord& wr = side == 0 ? w.left : w.right;
            const models::RailPoint p = pts.locate(side == 0 ? geometry::RailSide::Left : geometry::RailSide::Right, w.s_m.back());
            const double w_static = -(pts.motion(p, loaded).u_W.z() - pts.motion(p, gravity).u_W.z());
            const double w_run = wr.rail_deflection_m.back();
            worst_static = std::max(worst_static, std::abs(w_run / w_static - 1));
            worst_winkler = std::max(worst_winkler, std::abs(w_run / winkler(w.s_m.back(), axles, Qw) - 1));
            w_max = std::max(w_max, w_run);
            sumQ += wr.Q_N.back();
            Qmin = std::min(Qmin, wr.Q_N.back());
            Qmax = std::max(Qmax, wr.Q_N.back());
        }
    const double pads = r.pad_force_N.back(), ballast = r.ballast_force_N.back();
    std::printf("[ flexible track ] vehicle A at %.0f m/s, %.2f s: %ld steps, %d iterations at most, %ld unconverged, %ld track solves, "
                "%ld CVODE steps; CPU %.2f s; lowered %.4f mm at the start\n",
                V, T, r.loop.steps, r.loop.max_iterations_used, r.loop.unconverged_steps, r.track_solves, r.vehicle.steps, r.cpu_s,
                1e3 * r.start_lowering_m);
    std::printf("[ flexible track ] wheel loads %.1f .. %.1f kN (static %.1f kN); rail deflection under the wheels up to %.4f mm, "
                "largest deviation from the track's static deflection %.3f %%, from Winkler (W/8) %.2f %%\n",
                1e-3 * Qmin, 1e-3 * Qmax, 1e-3 * weight / 8, 1e3 * w_max, 100 * worst_static, 100 * worst_winkler);
    std::printf("[ flexible track ] weight %.1f kN, sum of wheel loads %.1f kN (%+.3f %%), pads %.1f kN (%+.3f %%), ballast %.1f kN (%+.3f %%)\n",
                1e-3 * weight, 1e-3 * sumQ, 100 * (sumQ / weight - 1), 1e-3 * pads, 100 * (pads / weight - 1), 1e-3 * ballast,
                100 * (ballast / weight - 1));
    // Found: 0.034 % from the static deflection (the dynamic part at 5 m/s and the start transient's
    // rest), 0.81 % from Winkler (the discrete support, ±0.5 % in part 1, and the loads' 0.1 %
    // spread), pads and ballast +0.007 % (their damping and the track's inertia at the end).
    EXPECT_EQ(r.loop.unconverged_steps, 0);
    EXPECT_LT(worst_static, 0.001);
    EXPECT_LT(worst_winkler, 0.012);
    EXPECT_NEAR(sumQ / weight, 1.0, 5e-4);
    EXPECT_NEAR(pads / weight, 1.0, 5e-4);
    EXPECT_NEAR(ballast / weight, 1.0, 5e-4);
}

// Two flexible runs with the same input are the same to the bit (track state, wheel loads).
TEST(VehicleTrackCosim, FlexibleRunIsDeterministic) {
    auto run = [] {
        VtCase s = make_setup(10.0, 3.0);
        models::VehicleTrackOptions o;
        o.duration_s = 0.05;
        return models::run_vehicle_track(*s.vehicle, *s.rails, *s.fe, o);
    };
    const models::VehicleTrackResult a = run(), b = run();
    ASSERT_TRUE(a.complete) << a.stop_reason;
    EXPECT_TRUE(a.track_d_end == b.track_d_end);
    for (std::size_t k = 0; k < a.wheelsets.size(); ++k) {
        EXPECT_EQ(a.wheelsets[k].left.Q_N, b.wheelsets[k].left.Q_N);
        EXPECT_EQ(a.wheelsets[k].right.Y_N, b.wheelsets[k].right.Y_N);
        EXPECT_EQ(a.wheelsets[k].z_m, b.wheelsets[k].z_m);
    }
}

// The rails of the track and of the contact must be the same: a layout of another gauge is refused.
TEST(VehicleTrackCosim, RefusesRailsOfAnotherGauge) {
    VtCase s = make_setup(5.0, 2.0);
    geometry::RailLayout l = s.rails->layout();
    l.gauge_m = 1.668;
    const geometry::RailGeometry other(*s.track, l);
    const models::TrackFeModel fe = models::build_track_fe(tt::one_type(44.0, TrackEnd::Absorbing), other);
    try {
        models::run_vehicle_track(*s.vehicle, other, fe, models::VehicleTrackOptions{});
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "gauge");
        EXPECT_NE(std::string(e.what()).find("1.6680"), std::string::npos) << e.what();
    }
}

// The step checks, on vehicle A at 20 m/s on the flexible straight track (no
// irregularities: the wheel load varies with the sleeper passing, 33 Hz, and the start transient's
// rest), over 0.1–0.25 s: the mean and the standard deviation of the leading wheel's Q and the
// mean rail deflection under it, at FE steps 1e-4 s and 5e-5 s (the exchange interval is the FE
// step here, so halving one halves the other).
TEST(VehicleTrackCosim, FlexibleFeStepConvergence) {
    auto stats = [](double dt, double& Q_mean, double& Q_std, double& w_mean) {
        VtCase s = make_setup(20.0, 7.0);
        models::VehicleTrackOptions o;
        o.duration_s = 0.25;
        o.fe_step_s = dt;
        o.record_every = std::lround(1e-3 / dt);
        const models::VehicleTrackResult r = models::run_vehicle_track(*s.vehicle, *s.rails, *s.fe, o);
        EXPECT_TRUE(r.complete) << r.stop_reason;
        EXPECT_EQ(r.loop.unconverged_steps, 0);
        double sq = 0, sqq = 0, sw = 0;
        int n = 0;
        for (std::size_t i = 0; i < r.t_s.size(); ++i) {
            if (r.t_s[i] < 0.1 - 1e-9) continue;
            const double Q = r.wheelsets[0].left.Q_N[i];
            sq += Q;
            sqq += Q * Q;
            sw += r.wheelsets[0].left.rail_deflection_m[i];
            ++n;
        }
        Q_mean = sq / n;
        Q_std = std::sqrt(std::max(0.0, sqq / n - Q_mean * Q_mean));
        w_mean = sw / n;
        std::printf("[ FE step ] dt %.0e s: %ld steps, %d iterations at most, %ld solves, CPU %.2f s; leading wheel Q mean %.2f N, "
                    "std %.2f N, rail deflection %.5f mm\n",
                    dt, r.loop.steps, r.loop.max_iterations_used, r.track_solves, r.cpu_s, Q_mean, Q_std, 1e3 * w_mean);
    };
    double m1, s1, w1, m2, s2, w2;
    stats(1e-4, m1, s1, w1);
    stats(5e-5, m2, s2, w2);
    std::printf("[ FE step ] halving the step: Q mean %+.4f %%, Q std %+.2f %% (%.2f N), rail deflection %+.4f %%\n",
                100 * (m2 / m1 - 1), 100 * (s2 / s1 - 1), s2 - s1, 100 * (w2 / w1 - 1));
    // Found now (loads extrapolated over the exchange, the default): mean −0.0001 %, σ +0.03 %,
    // deflection −0.0002 %. Found with the loads held (the text below):
    // mean −0.0017 %, deflection −0.0025 %; the standard deviation (136 N, 0.25 % of Q)
    // changes by 3.9 N = 2.9 % of itself: more than the 1 % on the statistics, but 0.007 % of
    // the load (docs/vehicle-track.md; the variation is small here, without irregularities).
    // Separated in VehicleTrackLong.HalvingTheFeStepAndTheExchangeInterval
    // (test_vehicle_track_exchange.cpp): the FE step alone moves σ by 0.19 %, the exchange interval
    // 0.1 -> 0.05 ms by 1.56 % (the vehicle's zero-order hold of the loads), and this window holds
    // the start transient's rest.
    EXPECT_NEAR(m2 / m1, 1.0, 1e-4);
    EXPECT_NEAR(w2 / w1, 1.0, 1e-4);
    EXPECT_LT(std::abs(s2 - s1), 1e-4 * m1);
}

// The moving active section (TrackStepping::active_margin_m; docs/vehicle-track.md) against the
// whole track: vehicle A at 20 m/s for 0.3 s on an 80 m straight track, the section 8 m beyond the
// outer wheelsets (moved every 3 m of travel, so twice in the run) against the full track. The
// held track ahead is at rest in its static state; the error is what the implicit step's coupling
// and the section's clamped ends reflect back to the wheels.
TEST(VehicleTrackCosim, ActiveSectionAgreesWithTheFullTrack) {
    VtCase s = make_setup(20.0, 7.0, 80.0, 20.0);
    auto run = [&](double margin) {
        models::VehicleTrackOptions o;
        o.duration_s = 0.3;
        o.record_every = 5;
        o.active_margin_m = margin;  // 0: the whole track
        o.active_hysteresis_m = 3.0;
        models::VehicleTrackResult r = models::run_vehicle_track(*s.vehicle, *s.rails, *s.fe, o);
        EXPECT_TRUE(r.complete) << r.stop_reason;
        EXPECT_EQ(r.loop.unconverged_steps, 0);
        std::printf("[ active section ] margin %.1f m: %ld of %ld DOFs active at the end, %ld sections, %ld solves, CPU %.2f s\n", margin,
                    r.track_active_dofs, r.track_dofs, r.track_sections, r.track_solves, r.cpu_s);
        return r;
    };
    const models::VehicleTrackResult full = run(0.0), part = run(8.0);
    ASSERT_EQ(full.t_s.size(), part.t_s.size());
    EXPECT_EQ(full.track_sections, 1);
    EXPECT_GE(part.track_sections, 3);  // the start's and two moves
    EXPECT_LT(part.track_active_dofs, full.track_dofs * 7 / 10);
    double dQ = 0, dY = 0, dw = 0, dz = 0, Qmax = 0, wmax = 0, dpads = 0;
    for (std::size_t k = 0; k < full.wheelsets.size(); ++k)
        for (std::size_t i = 0; i < full.t_s.size(); ++i) {
            for (int side = 0; side < 2; ++side) {
                const auto& a = side == 0 ? full.wheelsets[k].left : full.wheelsets[k].right;
                const auto& b = side == 0 ? part.wheelsets[k].left : part.wheelsets[k].right;
                dQ = std::max(dQ, std::abs(a.Q_N[i] - b.Q_N[i]));
                dY = std::max(dY, std::abs(a.Y_N[i] - b.Y_N[i]));
                dw = std::max(dw, std::abs(a.rail_deflection_m[i] - b.rail_deflection_m[i]));
                Qmax = std::max(Qmax, std::abs(a.Q_N[i]));
                wmax = std::max(wmax, std::abs(a.rail_deflection_m[i]));
            }
            dz = std::max(dz, std::abs(full.wheelsets[k].z_m[i] - part.wheelsets[k].z_m[i]));
        }
    for (std::size_t i = 0; i < full.pad_force_N.size(); ++i) dpads = std::max(dpads, std::abs(full.pad_force_N[i] - part.pad_force_N[i]));
    std::printf("[ active section ] against the whole track: |dQ| <= %.4g N of %.5g N, |dY| <= %.4g N, rail deflection %.4g m of %.4g m, "
                "wheelset z %.4g m, pad sum %.4g N\n", dQ, Qmax, dY, dw, wmax, dz, dpads);
    // Found: |dQ| 0.57 N of 55.7 kN (1.0e-5), |dY| 5.6 N, deflection 1.25e-8 m of 0.50 mm (2.5e-5),
    // z 1.3e-8 m, pad sum 15 N (the track held behind the vehicle keeps its last deflection).
    EXPECT_LT(dQ, 4e-5 * Qmax);
    EXPECT_LT(dY, 20.0);
    EXPECT_LT(dw, 1e-4 * wmax);
    EXPECT_LT(dz, 5e-8);
    EXPECT_LT(dpads, 60.0);
}

// The iterations after an exchange's first without a solve (VehicleTrackOptions::
// influence_iterations; TrackStepping::influence_iterations): the rail under the wheels from the
// first iteration's solve and the cached influence columns A⁻¹ e_j of the loaded DOFs, against a
// solve per iteration. The same fixed point: the runs differ by the round-off of the two routes,
// amplified at most to the iteration's tolerance (1e-10 m of rail displacement, through the Hertz
// stiffness ~1e9 N/m: ~0.1 N); the influence route solves once per exchange (and once per new
// column). Its CPU is not asserted: dearer on this mesh (docs/vehicle-track.md "The track's step").
TEST(VehicleTrackCosim, InfluenceIterationsAgreeWithASolvePerIteration) {
    VtCase s = make_setup(20.0, 4.0);
    auto run = [&](bool influence) {
        models::VehicleTrackOptions o;
        o.duration_s = 0.1;
        o.record_every = 5;
        o.influence_iterations = influence;
        models::VehicleTrackResult r = models::run_vehicle_track(*s.vehicle, *s.rails, *s.fe, o);
        EXPECT_TRUE(r.complete) << r.stop_reason;
        EXPECT_EQ(r.loop.unconverged_steps, 0);
        std::printf("[ influence ] %s: %ld exchanges, %ld iterations, %ld solves (%ld columns), CPU %.2f s\n",
                    influence ? "columns" : "solves ", r.loop.steps, r.loop.iterations, r.track_solves,
                    r.track_influence_columns, r.cpu_s);
        return r;
    };
    const models::VehicleTrackResult a = run(false), b = run(true);
    ASSERT_EQ(a.t_s.size(), b.t_s.size());
    EXPECT_EQ(a.track_influence_columns, 0);
    EXPECT_GT(b.track_influence_columns, 0);
    double dQ = 0, dY = 0, dw = 0, Qmax = 0, wmax = 0;
    for (std::size_t k = 0; k < a.wheelsets.size(); ++k)
        for (std::size_t i = 0; i < a.t_s.size(); ++i)
            for (int side = 0; side < 2; ++side) {
                const auto& x = side == 0 ? a.wheelsets[k].left : a.wheelsets[k].right;
                const auto& y = side == 0 ? b.wheelsets[k].left : b.wheelsets[k].right;
                dQ = std::max(dQ, std::abs(x.Q_N[i] - y.Q_N[i]));
                dY = std::max(dY, std::abs(x.Y_N[i] - y.Y_N[i]));
                dw = std::max(dw, std::abs(x.rail_deflection_m[i] - y.rail_deflection_m[i]));
                Qmax = std::max(Qmax, std::abs(x.Q_N[i]));
                wmax = std::max(wmax, std::abs(x.rail_deflection_m[i]));
            }
    const double dd = (a.track_d_end - b.track_d_end).cwiseAbs().maxCoeff();
    std::printf("[ influence ] columns against solves: |dQ| <= %.4g N of %.5g N, |dY| <= %.4g N, rail deflection %.4g m of %.4g m, "
                "final track state %.4g m\n", dQ, Qmax, dY, dw, wmax, dd);
    // Found (vehicle A, 20 m/s, 0.1 s): |dQ| 1.2e-4 N of 55.6 kN, |dY| 6.7e-5 N, deflection 6.4e-14 m,
    // final state 2.1e-14 m; 2 573 iterations both ways; 2 573 solves against 1 000 full solves + 1 152
    // columns (one full solve per exchange, every later iteration on the columns).
    EXPECT_LT(dQ, 1e-3);
    EXPECT_LT(dY, 1e-3);
    EXPECT_LT(dw, 1e-12);
    EXPECT_LT(dd, 1e-12);
    EXPECT_NEAR(static_cast<double>(b.loop.iterations), static_cast<double>(a.loop.iterations), 0.01 * a.loop.iterations);
    EXPECT_EQ(b.track_solves, b.loop.steps + b.track_influence_columns);  // one full solve per exchange
}
