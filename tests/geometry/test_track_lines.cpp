// Track centreline reconstruction against closed forms (thesis ch. 4 §4.1–4.2.1): circles, a helix,
// a clothoid (Fresnel integrals), a parabolic vertical curve, and the frames of a realistic 10 km
// line (orthonormal, continuous at joints, arc-length round trip). Each test prints its worst error.
#include "geometry/curved_track.hpp"

#include "realistic_line.hpp"
#include "frame_checks.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

using railcosim::geometry::CurvedTrack;
using railcosim::geometry::Segment;
using railcosim::geometry::TrackFrame;
using railcosim::geometry::TrackSample;
using Kind = railcosim::geometry::Segment::Kind;
using railcosim::geometry::testing::orthonormality_error;

namespace {

// Radius of the circle through three points: abc / (4·area).
double circumradius(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const double area2 = (b - a).cross(c - a).norm();  // twice the area
    return (b - a).norm() * (c - b).norm() * (a - c).norm() / (2.0 * area2);
}

// |dξ/ds| from frames at s ± h: the angle between the two tangents over 2h (exact for a circle).
double curvature_from_frames(const CurvedTrack& track, double s, double h) {
    const Eigen::Vector3d t0 = track.frame(s - h).tangent(), t1 = track.frame(s + h).tangent();
    return 2.0 * std::asin(0.5 * (t1 - t0).norm()) / (2.0 * h);
}

// Heading of the tangent's plan projection.
double plan_heading(const Eigen::Vector3d& t) { return std::atan2(t.y(), t.x()); }

const CurvedTrack& realistic_line() {
    static const CurvedTrack line = CurvedTrack::from_segments(railcosim::geometry::testing::realistic_line_segments(),
                                                               1.0, 0.5, 0.3, Eigen::Vector3d(1000.0, -200.0, 50.0));
    return line;
}

}  // namespace

// Circle of radius R: points on the analytic circle, the circle through triples of reconstructed
// points, and the curvature of the frames all give R to better than 1e-6 relative.
TEST(TrackGeometryAccuracy, CircularCurveRadius1000And6000) {
    for (const double signed_R : {1000.0, -6000.0}) {  // a left curve and a right curve
        const double R = std::abs(signed_R), heading0 = 0.3;
        const Eigen::Vector3d origin(100.0, -50.0, 7.0);
        const double L = 1500.0;
        const CurvedTrack track =
            CurvedTrack::from_segments({{Kind::Arc, L, 1.0 / signed_R, 0.0, 0.0, {}}}, 1.0, 0.5, heading0, origin);
        // Centre of the analytic circle: R to the left (η₀) of the start for a left curve.
        const Eigen::Vector3d eta0(-std::sin(heading0), std::cos(heading0), 0.0);
        const Eigen::Vector3d centre = origin + signed_R * eta0;
        double err_centre = 0.0, err_fit = 0.0, err_frames = 0.0;
        for (double s = 1.0; s <= L - 201.0; s += 7.3) {
            err_centre = std::max(err_centre, std::abs((track.frame(s).p_W - centre).norm() - R) / R);
            const double r_fit = circumradius(track.frame(s).p_W, track.frame(s + 100.0).p_W, track.frame(s + 200.0).p_W);
            err_fit = std::max(err_fit, std::abs(r_fit - R) / R);
            err_frames = std::max(err_frames, std::abs(curvature_from_frames(track, s, 0.5) * R - 1.0));
            EXPECT_EQ(track.frame(s).curvature, 1.0 / signed_R);
        }
        std::printf("R = %.0f m: relative radius error, analytic centre %.2e, 3-point circle %.2e, frames %.2e\n",
                    signed_R, err_centre, err_fit, err_frames);
        EXPECT_LT(err_centre, 1e-6);
        EXPECT_LT(err_fit, 1e-6);
        EXPECT_LT(err_frames, 1e-6);
    }
}

// Constant κ with constant grade g = sin γ: a helix. Closed form (curved_track.hpp): the tangent is
// (cosγ cosψ, cosγ sinψ, sinγ) with dψ/ds = κ/cosγ, so z = z0 + g·s, the plan projection is a circle
// of radius ρ = cos²γ/κ, and the 3-D curvature |dξ/ds| = cosγ·dψ/ds = κ.
TEST(TrackGeometryAccuracy, HelixFromArcWithGrade) {
    const double kappa = 1.0 / 500.0, g = 0.03, cg = std::sqrt(1.0 - g * g);
    const double rho = cg * cg / kappa;
    const double L = 1.5 * 2.0 * std::numbers::pi * cg / kappa;  // one and a half turns
    const Eigen::Vector3d origin(0.0, 0.0, 20.0);
    const CurvedTrack track = CurvedTrack::from_segments({{Kind::Arc, L, kappa, 0.0, g, {}}}, 1.0, 0.5, 0.0, origin);
    const Eigen::Vector2d plan_centre(0.0, rho);
    double err_z = 0.0, err_rho = 0.0, err_fit = 0.0, err_kappa = 0.0;
    for (double s = 1.0; s < L - 101.0; s += 5.1) {
        const TrackFrame f = track.frame(s);
        err_z = std::max(err_z, std::abs(f.p_W.z() - (20.0 + g * s)));
        err_rho = std::max(err_rho, std::abs((f.p_W.head<2>() - plan_centre).norm() - rho) / rho);
        auto plan = [&](double u) { Eigen::Vector3d p = track.frame(u).p_W; p.z() = 0.0; return p; };
        err_fit = std::max(err_fit, std::abs(circumradius(plan(s), plan(s + 50.0), plan(s + 100.0)) - rho) / rho);
        err_kappa = std::max(err_kappa, std::abs(curvature_from_frames(track, s, 0.5) / kappa - 1.0));
        EXPECT_NEAR(f.tangent().z(), g, 1e-12) << s;
    }
    std::printf("helix: |z - (z0 + g s)| %.2e m; plan radius cos^2(g)/k rel. error %.2e (centre), %.2e (3-point "
                "fit); |dxi/ds|/k - 1 %.2e\n", err_z, err_rho, err_fit, err_kappa);
    EXPECT_LT(err_z, 1e-9);
    EXPECT_LT(err_rho, 1e-6);
    EXPECT_LT(err_fit, 1e-6);
    EXPECT_LT(err_kappa, 1e-6);
    // The plan radius is NOT 1/κ: the difference (g² relative, 9e-4) is far above the tolerance.
    EXPECT_GT(std::abs(rho * kappa - 1.0), 100 * 1e-6);
}

// Clothoid from a straight, κ(s) = s/A² with A² = R·L: x = ∫cos(u²/2A²), y = ∫sin(u²/2A²), by the
// Fresnel power series; and κ from the frames' heading derivative is linear to 1e-9.
TEST(TrackGeometryAccuracy, ClothoidMatchesFresnelIntegrals) {
    const double L = 300.0, R = 600.0, A2 = R * L;
    const CurvedTrack track = CurvedTrack::from_segments({{Kind::Clothoid, L, 1.0 / R, 0.0, 0.0, {}}}, 1.0);
    auto fresnel = [A2](double s) {  // Σ (−1)^n s^(4n+1)/((4n+1)(2n)!(2A²)^2n), and the sine series
        double x = 0.0, y = 0.0, term = s;  // term = s^(2m+1) / (m! (2A²)^m), m = 0, 1, 2, ...
        for (int m = 0; m < 30; ++m) {
            const double sign = ((m / 2) % 2 == 0) ? 1.0 : -1.0;
            if (m % 2 == 0) x += sign * term / (2 * m + 1);
            else y += sign * term / (2 * m + 1);
            term *= s * s / (2.0 * A2) / (m + 1);
        }
        return Eigen::Vector2d(x, y);
    };
    double err_pos = 0.0, err_kappa = 0.0;
    for (double s = 0.0; s <= L; s += 2.9) {
        err_pos = std::max(err_pos, (track.frame(s).p_W.head<2>() - fresnel(s)).norm());
        if (s > 0.5 && s < L - 0.5) {
            const double h = 0.05;
            const double dpsi = std::remainder(plan_heading(track.frame(s + h).tangent()) -
                                               plan_heading(track.frame(s - h).tangent()), 2 * std::numbers::pi) / (2 * h);
            err_kappa = std::max(err_kappa, std::abs(dpsi - s / A2));
        }
    }
    std::printf("clothoid: |r - Fresnel| %.2e m; |dpsi/ds - s/A^2| %.2e 1/m\n", err_pos, err_kappa);
    EXPECT_LT(err_pos, 1e-8);
    EXPECT_LT(err_kappa, 1e-9);
    EXPECT_NEAR(track.heading_rad(L), L / (2.0 * R), 1e-12);
}

// Parabolic vertical curve (Segment::grade_end): z(u) = z0 + g0·u + (g1 − g0)·u²/(2L), grade linear,
// z'' = (g1 − g0)/L, the crest's summit not clipped, the grade continuing after the curve.
TEST(TrackVerticalCurve, ParabolaWithTheRightCoefficients) {
    const double z_origin = 12.0, L0 = 100.0, L = 400.0, L2 = 200.0, g0 = 0.002, g1 = -0.008;
    const CurvedTrack track = CurvedTrack::from_segments(
        {{Kind::Straight, L0, 0.0, 0.0, g0, {}}, {Kind::Straight, L, 0.0, 0.0, g0, g1}, {Kind::Straight, L2, 0.0, 0.0, g1, {}}},
        1.0, 0.5, 0.0, Eigen::Vector3d(0.0, 0.0, z_origin));
    const double z0 = z_origin + g0 * L0;
    auto z_exact = [&](double s) {
        if (s <= L0) return z_origin + g0 * s;
        if (s <= L0 + L) { const double u = s - L0; return z0 + g0 * u + 0.5 * (g1 - g0) * u * u / L; }
        return z0 + 0.5 * (g0 + g1) * L + g1 * (s - L0 - L);
    };
    auto grade_exact = [&](double s) { return s <= L0 ? g0 : s <= L0 + L ? g0 + (g1 - g0) * (s - L0) / L : g1; };
    double err_z = 0.0, err_grade = 0.0, err_curv = 0.0;
    for (double s = 0.0; s <= L0 + L + L2; s += 0.83) {
        const TrackFrame f = track.frame(s);
        err_z = std::max(err_z, std::abs(f.p_W.z() - z_exact(s)));
        err_grade = std::max({err_grade, std::abs(track.grade(s) - grade_exact(s)), std::abs(f.tangent().z() - grade_exact(s))});
        if (s > L0 + 0.01 && s < L0 + L - 0.01) {
            // ω = −γ' η₀ with γ' = z''/cosγ (no curvature, no cant): the vertical curvature
            const double cg = std::sqrt(1.0 - grade_exact(s) * grade_exact(s));
            const double gamma_rate = (g1 - g0) / L / cg;
            err_curv = std::max(err_curv, std::abs(track.angular_rate_per_length_W(s).dot(f.lateral()) + gamma_rate));
        }
    }
    std::printf("vertical curve (R_v = %.0f m): |z - parabola| %.2e m, |grade - linear| %.2e, |gamma' - z''/cos| %.2e 1/m\n",
                L / (g0 - g1), err_z, err_grade, err_curv);
    EXPECT_LT(err_z, 1e-9);
    EXPECT_LT(err_grade, 1e-12);
    EXPECT_LT(err_curv, 1e-12);
    // The summit of the crest lies inside the curve, u* = g0·L/(g0 − g1) = 80 m, above both ends.
    const double u_top = g0 * L / (g0 - g1);
    EXPECT_NEAR(track.frame(L0 + u_top).p_W.z(), z0 + 0.5 * g0 * u_top, 1e-9);
    EXPECT_GT(track.frame(L0 + u_top).p_W.z(), std::max(z0, z_exact(L0 + L)) + 0.05);
}

// A grade break WITHOUT a vertical curve becomes a 1 mm ramp of the grade: C1, and the level of the
// line after it is off the piecewise-linear profile by only ε·Δg/2.
TEST(TrackVerticalCurve, GradeBreakIsResolvedOverOneMillimetre) {
    const double g0 = 0.01, g1 = -0.01, eps = 1e-3;
    const CurvedTrack track = CurvedTrack::from_segments(
        {{Kind::Straight, 100.0, 0.0, 0.0, g0, {}}, {Kind::Straight, 100.0, 0.0, 0.0, g1, {}}}, 1.0);
    EXPECT_NEAR(track.grade(100.0), g0, 1e-15);
    EXPECT_NEAR(track.grade(100.0 + 0.5 * eps), 0.5 * (g0 + g1), 1e-12);
    EXPECT_NEAR(track.grade(100.0 + eps), g1, 1e-15);
    EXPECT_NEAR(track.frame(150.0).p_W.z(), 100.0 * g0 + 50.0 * g1 + 0.5 * eps * (g0 - g1), 1e-12);
}

// The shape-preserving spline at a curvature step and a cant step of a TABLE (no transition curve):
// the track's curvature and cant stay between the two levels, change monotonically, and are exact
// away from the step interval (no ringing).
TEST(TrackGeometryAccuracy, NoOvershootAtCurvatureAndCantSteps) {
    const double k1 = 1.0 / 500.0, c1 = -0.1;
    std::vector<TrackSample> table;
    for (int i = 0; i <= 30; ++i) {
        const double s = 10.0 * i;
        table.push_back({s, i <= 10 ? 0.0 : k1, i <= 10 ? 0.0 : c1, 0.0});
    }
    const CurvedTrack track(table);
    double prev_k = 0.0, prev_c = 0.0, lo_k = 0.0, hi_k = 0.0, lo_c = 0.0, hi_c = 0.0;
    for (double s = 0.0; s <= 300.0; s += 0.01) {
        const TrackFrame f = track.frame(s);
        lo_k = std::min(lo_k, f.curvature), hi_k = std::max(hi_k, f.curvature);
        lo_c = std::min(lo_c, f.cant_rad), hi_c = std::max(hi_c, f.cant_rad);
        ASSERT_GE(f.curvature, prev_k) << "curvature not monotone at s = " << s;
        ASSERT_LE(f.cant_rad, prev_c) << "cant not monotone at s = " << s;
        prev_k = f.curvature, prev_c = f.cant_rad;
        if (s < 100.0 || s > 110.0) {
            EXPECT_EQ(f.curvature, s < 100.0 ? 0.0 : k1) << s;
            EXPECT_EQ(f.cant_rad, s < 100.0 ? 0.0 : c1) << s;
        }
    }
    std::printf("curvature step 0 -> %.6f: range [%.3e, %.6f]; cant step 0 -> %.2f: range [%.4f, %.3e]\n", k1, lo_k,
                hi_k, c1, lo_c, hi_c);
    EXPECT_GE(lo_k, 0.0);
    EXPECT_LE(hi_k, k1);
    EXPECT_GE(lo_c, c1);
    EXPECT_LE(hi_c, 0.0);
}

// The realistic 10 km line: frames orthonormal everywhere, position C1 and frame continuous at
// every joint (checked from either side at 1e-7 m and by one-sided difference quotients).
TEST(TrackGeometryAccuracy, RealisticLineFramesOrthonormalAndContinuous) {
    const CurvedTrack& track = realistic_line();
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> any_s(track.s_begin(), track.s_end());
    double worst_ortho = 0.0;
    for (int i = 0; i < 20000; ++i) {
        const Eigen::Matrix3d R = track.frame(any_s(rng)).R_WT;
        worst_ortho = std::max(worst_ortho, orthonormality_error(R));
        ASSERT_NEAR(R.determinant(), 1.0, 1e-12);
    }
    double worst_jump_p = 0.0, worst_kink = 0.0, worst_jump_R = 0.0;
    for (double sj : railcosim::geometry::testing::realistic_line_joints()) {
        const double e = 1e-7, d = 1e-3;
        const TrackFrame a = track.frame(sj - e), b = track.frame(sj + e), c = track.frame(sj);
        worst_jump_p = std::max(worst_jump_p, (b.p_W - a.p_W - 2.0 * e * c.tangent()).norm());
        worst_jump_R = std::max(worst_jump_R, (b.R_WT - a.R_WT).cwiseAbs().maxCoeff());
        const Eigen::Vector3d left = (c.p_W - track.frame(sj - d).p_W) / d, right = (track.frame(sj + d).p_W - c.p_W) / d;
        worst_kink = std::max(worst_kink, (right - left).norm());
    }
    std::printf("realistic line: |R^T R - I| %.2e; at joints: position jump %.2e m, one-sided slopes differ by %.2e, "
                "|R(+) - R(-)| %.2e\n", worst_ortho, worst_jump_p, worst_kink, worst_jump_R);
    EXPECT_LT(worst_ortho, 1e-12);
    EXPECT_LT(worst_jump_p, 1e-10);
    EXPECT_LT(worst_kink, 1e-6);  // a C1 curve: ~ d·|r''| ≤ 1e-3 · 4e-4; a 1e-3 rad kink would give 1e-3
    EXPECT_LT(worst_jump_R, 1e-9);
}

// Points in the normal plane at s (offset along the canted η and ζ) map back to s to 1e-9 m, on a
// curved, canted, graded line with vertical curves.
TEST(TrackGeometryAccuracy, ArcLengthRoundTripOnRealisticLine) {
    const CurvedTrack& track = realistic_line();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> any_s(track.s_begin() + 1.0, track.s_end() - 1.0), lateral(-2.5, 2.5),
        normal(-1.0, 6.5), guess_off(-5.0, 5.0);
    double worst = 0.0;
    for (int i = 0; i < 2000; ++i) {
        const double s = any_s(rng);
        const TrackFrame f = track.frame(s);
        const Eigen::Vector3d p = f.p_W + lateral(rng) * f.lateral() + normal(rng) * f.normal();
        worst = std::max(worst, std::abs(track.arc_length_of(p, s + guess_off(rng)) - s));
    }
    std::printf("arc_length_of round trip over 2000 points: worst |s - s0| %.2e m\n", worst);
    EXPECT_LT(worst, 1e-9);
}
