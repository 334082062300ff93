#include "geometry/curved_track.hpp"

#include "geometry/track.hpp"
#include "frame_checks.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

using railcosim::geometry::CurvedTrack;
using railcosim::geometry::Segment;
using railcosim::geometry::StraightTrack;
using railcosim::geometry::TrackFrame;
using railcosim::geometry::TrackSample;
using Kind = railcosim::geometry::Segment::Kind;
using railcosim::geometry::testing::orthonormality_error;

namespace {

CurvedTrack mixed_line() {
    // straight – clothoid with cant ramp – arc with cant – clothoid out – straight, on grades.
    return CurvedTrack::from_segments({{Kind::Straight, 100.0, 0.0, 0.0, 0.0},
                                       {Kind::Clothoid, 150.0, 1.0 / 600.0, -0.1, 0.01},
                                       {Kind::Arc, 300.0, 1.0 / 600.0, -0.1, 0.01},
                                       {Kind::Clothoid, 150.0, 0.0, 0.0, -0.005},
                                       {Kind::Straight, 100.0, 0.0, 0.0, 0.0}},
                                      1.0, 0.5, 0.4, Eigen::Vector3d(10.0, -5.0, 2.0));
}

}  // namespace

TEST(CurvedTrack, CircularCurveRadius) {
    const double R = 1000.0;
    const CurvedTrack track = CurvedTrack::from_segments({{Kind::Arc, 500.0, 1.0 / R, 0.0, 0.0}}, 1.0);
    const Eigen::Vector3d centre(0.0, R, 0.0);  // left turn from the origin heading along +x
    double worst = 0.0;
    for (double s = 0.0; s <= 500.0; s += 0.73) {
        const TrackFrame f = track.frame(s);
        worst = std::max(worst, std::abs((f.p_W - centre).norm() - R) / R);
        // closed form of the arc
        EXPECT_NEAR(f.p_W.x(), R * std::sin(s / R), 1e-6);
        EXPECT_NEAR(f.p_W.y(), R * (1.0 - std::cos(s / R)), 1e-6);
        EXPECT_NEAR(f.curvature, 1.0 / R, 1e-15);
    }
    EXPECT_LT(worst, 1e-6);
    EXPECT_LT(worst, 1e-10);  // RK4 + Hermite are far better than the brief's 1e-6
}

TEST(CurvedTrack, HelixFromConstantCurvatureAndGrade) {
    const double kappa = 1.0 / 300.0, g = 0.05;  // centreline curvature, dz/ds
    const double cg = std::sqrt(1.0 - g * g);
    const double rho = cg * cg / kappa;            // plan radius of a helix with curvature κ
    const double pitch_per_rad = g * cg / kappa;   // dz/dψ
    const double L = 2.0 * 2.0 * std::numbers::pi * cg / kappa;  // two turns
    std::vector<TrackSample> table;
    for (int i = 0; i <= 100; ++i) {
        const double s = L * i / 100.0;
        table.push_back({s, kappa, 0.0, g * s});
    }
    const CurvedTrack track(table, 0.5);
    const Eigen::Vector3d centre(0.0, rho, 0.0);
    double prev_angle = -std::numbers::pi / 2, unwrapped = 0.0;
    const int N = 2000;
    for (int i = 0; i <= N; ++i) {
        const double s = L * i / N;
        const TrackFrame f = track.frame(s);
        const Eigen::Vector2d d = (f.p_W - centre).head<2>();
        EXPECT_NEAR(d.norm(), rho, 1e-6 * rho) << s;
        const double a = std::atan2(d.y(), d.x());
        unwrapped += std::remainder(a - prev_angle, 2.0 * std::numbers::pi);
        prev_angle = a;
        if (i > 0) {
            EXPECT_NEAR(f.p_W.z() / unwrapped, pitch_per_rad, 1e-6 * pitch_per_rad) << s;
        }
        EXPECT_NEAR(f.tangent().z(), g, 1e-12);
    }
    EXPECT_NEAR(unwrapped, 4.0 * std::numbers::pi, 1e-6 * 4.0 * std::numbers::pi);
}

TEST(CurvedTrack, ClothoidTurningRateIsLinear) {
    const double L1 = 100.0, Lc = 200.0, R = 500.0;
    const CurvedTrack track = CurvedTrack::from_segments(
        {{Kind::Straight, L1, 0.0, 0.0, 0.0}, {Kind::Clothoid, Lc, 1.0 / R, 0.0, 0.0}, {Kind::Arc, 200.0, 1.0 / R, 0.0, 0.0}},
        2.0);
    const double h = 1e-3;
    for (double s = L1 + 0.5; s < L1 + Lc - 0.5; s += 3.1) {
        const double kappa = (s - L1) / Lc / R;
        EXPECT_NEAR(track.angular_rate_per_length_W(s).z(), kappa, 1e-12) << s;
        // turning rate of the frame itself, by central differences of the heading of ξ
        const Eigen::Vector3d t0 = track.frame(s - h).tangent(), t1 = track.frame(s + h).tangent();
        const double dpsi = std::atan2(t0.x() * t1.y() - t0.y() * t1.x(), t0.dot(t1)) / (2 * h);
        EXPECT_NEAR(dpsi, kappa, 1e-8) << s;
    }
    // heading at the end of the clothoid: ∫κ ds = Lc / (2R)
    EXPECT_NEAR(track.heading_rad(L1 + Lc), Lc / (2.0 * R), 1e-9);
}

TEST(CurvedTrack, FramesOrthonormalAndContinuousAcrossJoins) {
    const CurvedTrack track = mixed_line();
    for (double s = 0.0; s <= 800.0; s += 0.37) {
        const Eigen::Matrix3d R = track.frame(s).R_WT;
        EXPECT_LT(orthonormality_error(R), 1e-12) << s;
        EXPECT_NEAR(R.determinant(), 1.0, 1e-12) << s;
    }
    // Grade breaks (at 100, 550, 700 m) are kinks of the profile, resolved over 1e-3 m by the
    // elevation spline: the frame is continuous there, checked at ±1e-9 m.
    for (double sj : {100.0, 250.0, 550.0, 700.0}) {
        const double e = 1e-9;
        const TrackFrame a = track.frame(sj - e), b = track.frame(sj + e);
        EXPECT_LT((a.p_W - b.p_W).norm(), 3e-9) << sj;
        EXPECT_LT((a.R_WT - b.R_WT).cwiseAbs().maxCoeff(), 1e-7) << sj;
    }
    // Level line: curvature (clothoids) and cant (ramps) continuous; ±1e-6 m gives < 1e-6.
    const CurvedTrack level = CurvedTrack::from_segments({{Kind::Straight, 100.0, 0.0, 0.0, 0.0},
                                                          {Kind::Clothoid, 150.0, 1.0 / 600.0, -0.1, 0.0},
                                                          {Kind::Arc, 300.0, 1.0 / 600.0, -0.1, 0.0},
                                                          {Kind::Clothoid, 150.0, 0.0, 0.0, 0.0},
                                                          {Kind::Straight, 100.0, 0.0, 0.0, 0.0}});
    for (double sj : {100.0, 250.0, 550.0, 700.0}) {
        const double e = 1e-6;
        const TrackFrame a = level.frame(sj - e), b = level.frame(sj + e);
        EXPECT_LT((a.p_W - b.p_W).norm(), 3e-6) << sj;
        EXPECT_LT((a.R_WT - b.R_WT).cwiseAbs().maxCoeff(), 1e-6) << sj;
        EXPECT_LT(orthonormality_error(a.R_WT), 1e-12);
    }
}

TEST(CurvedTrack, AngularRateMatchesFrameDerivative) {
    // Smooth vertical curve, cant ramp and curvature ramp from a table.
    std::vector<TrackSample> table;
    for (int i = 0; i <= 200; ++i) {
        const double s = 2.0 * i;
        table.push_back({s, s / 400.0 / 800.0, -0.0003 * s, 2e-5 * s * s});
    }
    const CurvedTrack track(table);
    const double h = 1e-4;
    for (double s = 4.77; s < 395.0; s += 6.0) {  // off the 2 m knots (z'' jumps there)
        const Eigen::Matrix3d dR = (track.frame(s + h).R_WT - track.frame(s - h).R_WT) / (2 * h);
        const Eigen::Matrix3d W = dR * track.frame(s).R_WT.transpose();
        const Eigen::Vector3d w(W(2, 1), W(0, 2), W(1, 0));
        EXPECT_LT((w - track.angular_rate_per_length_W(s)).norm(), 1e-7) << s;
        // and the origin moves along ξ at unit speed
        const Eigen::Vector3d dp = (track.frame(s + h).p_W - track.frame(s - h).p_W) / (2 * h);
        EXPECT_LT((dp - track.frame(s).tangent()).norm(), 1e-7) << s;
    }
}

TEST(CurvedTrack, CantTiltsNormalByCantAngle) {
    const double phi = railcosim::geometry::cant_from_cross_level(0.15, 1.5);
    EXPECT_NEAR(phi, std::asin(0.1), 1e-15);
    const CurvedTrack track =
        CurvedTrack::from_segments({{Kind::Straight, 50.0, 0.0, phi, 0.0}, {Kind::Arc, 300.0, 1.0 / 800.0, phi, 0.0}});
    for (double s : {50.0, 60.0, 123.4, 349.0}) {
        const TrackFrame f = track.frame(s);
        EXPECT_NEAR(std::acos(std::clamp(f.normal().z(), -1.0, 1.0)), phi, 1e-9) << s;
        EXPECT_NEAR(f.lateral().z(), std::sin(phi), 1e-12) << s;  // φ > 0 raises the left rail
        EXPECT_NEAR(f.cant_rad, phi, 1e-15);
        EXPECT_NEAR(f.normal().dot(f.tangent()), 0.0, 1e-15);
    }
    // the ramp: half the cant halfway along the first segment
    EXPECT_NEAR(std::acos(track.frame(25.0).normal().z()), 0.5 * phi, 1e-9);
}

TEST(CurvedTrack, ArcLengthOfRoundTrips) {
    const CurvedTrack track = mixed_line();
    for (double s0 : {3.0, 99.9, 100.0, 180.25, 400.0, 551.0, 690.0, 777.7}) {
        const TrackFrame f = track.frame(s0);
        EXPECT_NEAR(track.arc_length_of(f.p_W, s0 + 4.0), s0, 1e-9) << s0;
        EXPECT_NEAR(track.arc_length_of(f.p_W + f.lateral(), s0 - 3.0), s0, 1e-9) << s0;
        EXPECT_NEAR(track.arc_length_of(f.p_W - f.lateral() + 0.5 * f.normal(), s0), s0, 1e-9) << s0;
    }
    const double R = 1000.0;
    const CurvedTrack arc = CurvedTrack::from_segments({{Kind::Arc, 500.0, 1.0 / R, 0.0, 0.0}});
    for (double s0 = 1.0; s0 < 500.0; s0 += 49.5) {
        const TrackFrame f = arc.frame(s0);
        EXPECT_NEAR(arc.arc_length_of(f.p_W + f.lateral(), 0.5 * s0), s0, 1e-9) << s0;
    }
}

TEST(CurvedTrack, StraightCaseEqualsStraightTrack) {
    const std::vector<TrackSample> table{{0.0, 0.0, 0.0, 0.0}, {100.0, 0.0, 0.0, 0.0}, {300.0, 0.0, 0.0, 0.0}};
    const CurvedTrack track(table);
    const StraightTrack ref;
    const Eigen::Vector3d o(3.0, 4.0, 5.0);
    const CurvedTrack turned(table, 0.5, 0.7, o);
    const StraightTrack ref_turned(0.7, o);
    for (double s = 0.0; s <= 300.0; s += 1.9) {
        const TrackFrame a = track.frame(s), b = ref.frame(s);
        EXPECT_EQ(a.R_WT, b.R_WT) << s;  // exactly
        EXPECT_LT((a.p_W - b.p_W).norm(), 1e-12) << s;
        EXPECT_EQ(a.curvature, 0.0);
        EXPECT_EQ(a.cant_rad, 0.0);
        EXPECT_EQ(track.angular_rate_per_length_W(s), Eigen::Vector3d::Zero());
        const TrackFrame c = turned.frame(s), d = ref_turned.frame(s);
        EXPECT_LT((c.R_WT - d.R_WT).cwiseAbs().maxCoeff(), 1e-15) << s;
        EXPECT_LT((c.p_W - d.p_W).norm(), 1e-11) << s;
    }
    EXPECT_FALSE(track.describe().empty());
}

TEST(CurvedTrack, RejectsBadInput) {
    EXPECT_THROW(CurvedTrack({{0.0, 0.0, 0.0, 0.0}}), std::invalid_argument);
    EXPECT_THROW(CurvedTrack({{0.0, 0.0, 0.0, 0.0}, {0.0, 0.0, 0.0, 0.0}}), std::invalid_argument);
    EXPECT_THROW(CurvedTrack({{0.0, 0.0, 0.0, 0.0}, {1.0, 0.0, 0.0, 2.0}}), std::invalid_argument);  // dz/ds = 2
    EXPECT_THROW(CurvedTrack({{0.0, 0.0, 0.0, 0.0}, {1.0, 0.0, 0.0, 0.0}}, 0.0), std::invalid_argument);
    EXPECT_THROW(CurvedTrack::from_segments({}), std::invalid_argument);
}
