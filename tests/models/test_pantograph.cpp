// Lumped-mass pantograph (src/models/pantograph.hpp, thesis §13.3.2 Eq. 13.10–13.14): static
// equilibrium, step response of one stage against the closed form of a damped oscillator, strip
// kinematics (Eq. 7.1–7.2).
#include "models/pantograph.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "core/case.hpp"
#include "geometry/track.hpp"
#include "io/case_loader.hpp"

using namespace railcosim;
using Eigen::Vector3d;

namespace {

const std::string kCasePath = std::string(RAILCOSIM_SOURCE_DIR) + "/examples/en50318/300kmh.yaml";

// Contact load on the strip: the wire pushes the strip down along the track normal with F.
cosim::ContactLoad load_of(double F, const geometry::TrackGeometry& track, double s) {
    cosim::ContactLoad l;
    const Vector3d n = track.frame(s).normal();
    for (int i = 0; i < 3; ++i) l.force_W[i] = -F * n[i];
    l.in_contact = 1;
    return l;
}

PantographConfig one_stage(double m, double k, double c, double f_static) {
    PantographConfig p;
    p.name = "single";
    p.stages.push_back({m, k, c});
    p.static_force = f_static;
    p.roof_height = 4.0;
    p.strip_length = 1.2;
    return p;
}

}  // namespace

// With the contact force equal to the static uplift the initial state is an equilibrium
// (Eq. 13.14 right-hand side (F_c,0 − F_c) = 0): nothing moves, to round-off.
TEST(Pantograph, StaticContactForceKeepsTheEn50318PantographAtRest) {
    const Case c = io::load_case(kCasePath);
    const geometry::StraightTrack track(c.track.heading_rad);
    const PantographConfig& pc = c.pantographs.at(0);
    const double dt = 1e-3, V = c.simulation.speed, head = 1.3;
    const models::LumpedPantograph p(pc, track, V, 0.0, dt, head);
    EXPECT_EQ(p.stages(), 2);
    EXPECT_EQ(p.name(), "reference");
    EXPECT_DOUBLE_EQ(p.static_force(), 120.0);
    EXPECT_DOUBLE_EQ(p.strip_length(), 1.2);
    models::PantographState s = p.static_state(p.static_force(), 0.0), next;
    EXPECT_NEAR(s.z[1], head, 1e-15);  // the head stage is at the given head height
    EXPECT_LT(s.z[0], s.z[1]);
    const Eigen::VectorXd z0 = s.z;
    for (int i = 0; i < 2000; ++i) {
        p.step(s, load_of(p.static_force(), track, p.position(s.t + dt)), next);
        s = next;
    }
    EXPECT_NEAR(s.t, 2.0, 1e-12);
    EXPECT_LT((s.z - z0).lpNorm<Eigen::Infinity>(), 1e-12);
    EXPECT_LT(s.zd.lpNorm<Eigen::Infinity>(), 1e-12);
    // ... and a different force does move it (the check above can fail).
    p.step(s, load_of(p.static_force() + 10.0, track, p.position(s.t + dt)), next);
    EXPECT_LT(next.z[1], z0[1] - 1e-7);
}

// One stage m, k, c under a step ΔF of the contact force (force on the mass, down):
//     Δz(t) = −(ΔF/k) [1 − e^{−ζωt}(cos ω_d t + ζ/sqrt(1−ζ²) sin ω_d t)],
// ω = sqrt(k/m), ζ = c/(2 m ω), ω_d = ω sqrt(1 − ζ²); final value −ΔF/k, overshoot
// exp(−πζ/sqrt(1−ζ²)) (any vibration text, e.g. Rao, Mechanical Vibrations §4.6).
TEST(Pantograph, OneStageStepResponseMatchesDampedOscillator) {
    const geometry::StraightTrack track;
    const double m = 10.0, k = 1000.0, c = 100.0, F0 = 100.0, dF = 20.0, dt = 1e-4;
    const double w = std::sqrt(k / m), zeta = c / (2.0 * m * w), wd = w * std::sqrt(1.0 - zeta * zeta);
    ASSERT_NEAR(zeta, 0.5, 1e-12);
    const models::LumpedPantograph p(one_stage(m, k, c, F0), track, 50.0, 0.0, dt, 0.8);
    models::PantographState s = p.static_state(p.static_force(), 0.0), next;
    const double z0 = s.z[0];
    EXPECT_NEAR(z0, 0.8, 1e-15);
    const double dz_final = -dF / k;
    auto exact = [&](double t) {
        return dz_final * (1.0 - std::exp(-zeta * w * t) * (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t)));
    };
    double max_err = 0.0, peak = 0.0;
    for (int i = 0; i < 100000; ++i) {  // 10 s ≫ 1/(ζω) = 0.2 s
        p.step(s, load_of(F0 + dF, track, p.position(s.t + dt)), next);
        s = next;
        const double dz = s.z[0] - z0;
        peak = std::min(peak, dz);
        // The trapezoidal rule sees the step as a ramp over the first step: an O(Δt) time shift of
        // the response, |ż| ≤ ω |Δz_final| so the error is ≤ ω Δt |Δz_final| = 1e-3 |Δz_final|.
        max_err = std::max(max_err, std::abs(dz - exact(s.t)));
    }
    EXPECT_LT(max_err, 1e-3 * std::abs(dz_final));
    EXPECT_NEAR(s.z[0] - z0, dz_final, 1e-9 * std::abs(dz_final));
    EXPECT_NEAR(s.zd[0], 0.0, 1e-12);
    const double overshoot = std::exp(-std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta));  // 16.3 %
    EXPECT_NEAR(peak / dz_final - 1.0, overshoot, 1e-3);
}

// Two stages, static: under a step ΔF both springs are in series, the head settles at
// −ΔF (1/k1 + 1/k2) and the frame at −ΔF/k1 (EN 50318 reference pantograph data).
TEST(Pantograph, TwoStageStaticStiffnessIsSeriesSprings) {
    const Case c = io::load_case(kCasePath);
    const geometry::StraightTrack track;
    const PantographConfig& pc = c.pantographs.at(0);
    const double k1 = pc.stages[0].stiffness, k2 = pc.stages[1].stiffness, dF = 5.0, dt = 1e-3;
    const models::LumpedPantograph p(pc, track, 0.0, 0.0, dt, 1.0);
    models::PantographState s = p.static_state(p.static_force(), 0.0), next;
    const Eigen::VectorXd z0 = s.z;
    for (int i = 0; i < 60000; ++i) {  // 60 s: frame mode ω ≈ sqrt(50/22.2) = 1.5 rad/s, ζ ≈ 90/(2·22.2·1.5) = 1.35, slowest decay rate ≈ 0.66/s
        p.step(s, load_of(p.static_force() + dF, track, 0.0), next);
        s = next;
    }
    EXPECT_NEAR(s.z[0] - z0[0], -dF / k1, 1e-6 * dF / k1);
    EXPECT_NEAR(s.z[1] - z0[1], -dF * (1.0 / k1 + 1.0 / k2), 1e-6 * dF / k1);
}

// Eq. 7.1–7.2: strip ends a, b = r_head ∓ (l_cs/2) η, at roof height + head-stage height along ζ,
// the base at s0 + V t along the track; both ends move with V ξ + ż_head ζ.
TEST(Pantograph, StripEndsAcrossTheTrackAtRoofPlusHeadHeight) {
    const double heading = 0.4;
    const geometry::StraightTrack track(heading);
    PantographConfig pc = one_stage(10.0, 1000.0, 100.0, 100.0);
    pc.strip_length = 1.45;
    pc.roof_height = 3.9;
    const double V = 80.0, s0 = 12.0, head = 1.6;
    const models::LumpedPantograph p(pc, track, V, s0, 1e-3, head);
    models::PantographState s = p.static_state(p.static_force(), 0.25);
    s.z[0] = head + 0.03;
    s.zd[0] = -0.2;
    EXPECT_DOUBLE_EQ(p.position(0.25), s0 + V * 0.25);
    EXPECT_DOUBLE_EQ(p.roof_height(), 3.9);
    const cosim::StripKinematics k = p.strip(s);
    const Vector3d xi(std::cos(heading), std::sin(heading), 0.0), eta(-std::sin(heading), std::cos(heading), 0.0);
    const Vector3d centre = (s0 + V * 0.25) * xi + (3.9 + head + 0.03) * Vector3d::UnitZ();
    const Vector3d a(k.p_a_W[0], k.p_a_W[1], k.p_a_W[2]), b(k.p_b_W[0], k.p_b_W[1], k.p_b_W[2]);
    EXPECT_NEAR((a - (centre - 0.5 * 1.45 * eta)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((b - (centre + 0.5 * 1.45 * eta)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((b - a).norm(), 1.45, 1e-12);
    const Vector3d va(k.v_a_W[0], k.v_a_W[1], k.v_a_W[2]), vb(k.v_b_W[0], k.v_b_W[1], k.v_b_W[2]);
    const Vector3d v_exact = V * xi - 0.2 * Vector3d::UnitZ();
    EXPECT_NEAR((va - v_exact).norm(), 0.0, 1e-12);
    EXPECT_NEAR((vb - v_exact).norm(), 0.0, 1e-12);
    EXPECT_NEAR(k.n_W[2], 1.0, 1e-15);
    EXPECT_DOUBLE_EQ(k.time_s, 0.25);
}

// Static compliance of the head of a series of stages: Σ 1/k_i (springs in series), and the static
// state under a smaller contact force rises by exactly that compliance times the difference.
TEST(Pantograph, StaticStateFollowsTheSeriesCompliance) {
    const Case c = io::load_case(kCasePath);
    const geometry::StraightTrack track(c.track.heading_rad);
    const PantographConfig& pc = c.pantographs.at(0);
    const models::LumpedPantograph p(pc, track, 0.0, 0.0, 1e-3, 1.3);
    const double series = 1.0 / pc.stages[0].stiffness + 1.0 / pc.stages[1].stiffness;  // 1/50 + 1/4200 m/N
    EXPECT_NEAR(p.head_compliance(), series, 1e-12 * series);
    const models::PantographState s = p.static_state(p.static_force() - 10.0, 0.0);
    EXPECT_NEAR(s.z[1] - 1.3, 10.0 * series, 1e-12);
    EXPECT_NEAR(s.z[0] - p.static_state(p.static_force(), 0.0).z[0], 10.0 / pc.stages[0].stiffness, 1e-12);
}
