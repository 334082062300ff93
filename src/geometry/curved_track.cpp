#include "geometry/curved_track.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace railcosim::geometry {

namespace {

std::vector<double> column(const std::vector<TrackSample>& t, double TrackSample::*m) {
    std::vector<double> v;
    v.reserve(t.size());
    for (const auto& r : t) v.push_back(r.*m);
    return v;
}

// Index k of the database interval [s_k, s_{k+1}] that holds s (s inside the range).
std::size_t find_interval(const std::vector<double>& s_db, double s) {
    auto it = std::upper_bound(s_db.begin(), s_db.end(), s);
    std::size_t k = (it == s_db.begin()) ? 0 : static_cast<std::size_t>(it - s_db.begin()) - 1;
    return std::min(k, s_db.size() - 2);
}

// Elevation of a plain table: a C1 cubic Hermite with the shape-preserving (PCHIP) slopes, so a
// survey profile does not overshoot between samples.
CubicHermiteSpline elevation_from_table(const std::vector<TrackSample>& t) {
    MonotoneCubicSpline pchip(column(t, &TrackSample::s_m), column(t, &TrackSample::z_m));
    return CubicHermiteSpline(pchip.knots(), pchip.values(), pchip.slopes());
}

CubicHermiteSpline elevation_with_grades(const std::vector<TrackSample>& t, std::vector<double> grade_dzds) {
    if (grade_dzds.size() != t.size())
        throw std::invalid_argument(fmt::format("CurvedTrack: {} grades for {} samples", grade_dzds.size(), t.size()));
    return CubicHermiteSpline(column(t, &TrackSample::s_m), column(t, &TrackSample::z_m), std::move(grade_dzds));
}

}  // namespace

CurvedTrack::CurvedTrack(std::vector<TrackSample> table, double ode_step_m, double heading0_rad,
                         Eigen::Vector3d origin_W)
    : CurvedTrack(table, elevation_from_table(table), ode_step_m, heading0_rad, std::move(origin_W)) {}

CurvedTrack::CurvedTrack(std::vector<TrackSample> table, std::vector<double> grade_dzds, double ode_step_m,
                         double heading0_rad, Eigen::Vector3d origin_W)
    : CurvedTrack(table, elevation_with_grades(table, std::move(grade_dzds)), ode_step_m, heading0_rad,
                  std::move(origin_W)) {}

CurvedTrack::CurvedTrack(const std::vector<TrackSample>& table, CubicHermiteSpline z, double ode_step_m,
                         double heading0_rad, Eigen::Vector3d origin_W)
    : kappa_(column(table, &TrackSample::s_m), column(table, &TrackSample::curvature_1pm)),
      cant_(column(table, &TrackSample::s_m), column(table, &TrackSample::cant_rad)),
      z_(std::move(z)),
      heading0_(heading0_rad) {
    if (!(ode_step_m > 0.0) || !std::isfinite(ode_step_m))
        throw std::invalid_argument(fmt::format("CurvedTrack: ode step must be > 0, got {}", ode_step_m));
    if (!std::isfinite(heading0_rad) || !origin_W.allFinite())
        throw std::invalid_argument("CurvedTrack: non-finite heading or origin");

    // State y = (x, y, z, ψ); dy/ds = (cosγ cosψ, cosγ sinψ, sinγ, κ/cosγ), thesis Eq. 4.1.
    using State = std::array<double, 4>;
    auto rhs = [this](double s, const State& y) {
        const double sg = grade_sin(s), cg = std::sqrt(1.0 - sg * sg);
        return State{cg * std::cos(y[3]), cg * std::sin(y[3]), sg, kappa_.value(s) / cg};
    };
    auto record = [this](double s, const State& y) {
        const double sg = grade_sin(s), cg = std::sqrt(1.0 - sg * sg);
        s_db_.push_back(s);
        r_db_.emplace_back(y[0], y[1], y[2]);
        psi_db_.push_back(y[3]);
        dpsi_db_.push_back(kappa_.value(s) / cg);
        t_db_.push_back(tangent_at(y[3], sg));
    };

    const auto& knots = kappa_.knots();
    State y{origin_W.x(), origin_W.y(), origin_W.z(), heading0_rad};
    record(knots.front(), y);
    for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
        const double a = knots[k], b = knots[k + 1];
        const int n = std::max(1, static_cast<int>(std::ceil((b - a) / ode_step_m - 1e-9)));
        for (int i = 0; i < n; ++i) {
            const double s = a + (b - a) * i / n;
            const double s1 = (i + 1 == n) ? b : a + (b - a) * (i + 1) / n;
            const double h = s1 - s;
            auto add = [](const State& u, const State& v, double f) {
                return State{u[0] + f * v[0], u[1] + f * v[1], u[2] + f * v[2], u[3] + f * v[3]};
            };
            const State k1 = rhs(s, y);
            const State k2 = rhs(s + 0.5 * h, add(y, k1, 0.5 * h));
            const State k3 = rhs(s + 0.5 * h, add(y, k2, 0.5 * h));
            const State k4 = rhs(s1, add(y, k3, h));
            for (int j = 0; j < 4; ++j) y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            record(s1, y);
        }
    }
}

double CurvedTrack::grade_sin(double s) const {
    const double sg = z_.derivative(s);
    if (!(std::abs(sg) < 1.0))
        throw std::invalid_argument(fmt::format("CurvedTrack: |dz/ds| = {} >= 1 at s = {} m", std::abs(sg), s));
    return sg;
}

Eigen::Vector3d CurvedTrack::tangent_at(double psi, double sin_g) const {
    const double cg = std::sqrt(1.0 - sin_g * sin_g);
    return {cg * std::cos(psi), cg * std::sin(psi), sin_g};
}

double CurvedTrack::heading_rad(double s) const {
    if (s <= s_db_.front()) return psi_db_.front();
    if (s >= s_db_.back()) return psi_db_.back();
    const std::size_t k = find_interval(s_db_, s);
    const double h = s_db_[k + 1] - s_db_[k], u = (s - s_db_[k]) / h;
    const double u2 = u * u, u3 = u2 * u;
    return (2 * u3 - 3 * u2 + 1) * psi_db_[k] + (u3 - 2 * u2 + u) * h * dpsi_db_[k] +
           (-2 * u3 + 3 * u2) * psi_db_[k + 1] + (u3 - u2) * h * dpsi_db_[k + 1];
}

Eigen::Vector3d CurvedTrack::position(double s) const {
    if (s <= s_db_.front()) return r_db_.front() + (s - s_db_.front()) * t_db_.front();
    if (s >= s_db_.back()) return r_db_.back() + (s - s_db_.back()) * t_db_.back();
    const std::size_t k = find_interval(s_db_, s);
    const double h = s_db_[k + 1] - s_db_[k], u = (s - s_db_[k]) / h;
    const double u2 = u * u, u3 = u2 * u;
    return (2 * u3 - 3 * u2 + 1) * r_db_[k] + ((u3 - 2 * u2 + u) * h) * t_db_[k] +
           (-2 * u3 + 3 * u2) * r_db_[k + 1] + ((u3 - u2) * h) * t_db_[k + 1];
}

TrackFrame CurvedTrack::frame(double s_m) const {
    const double sc = std::clamp(s_m, s_begin(), s_end());
    const double psi = heading_rad(s_m);
    const double sg = grade_sin(sc), cg = std::sqrt(1.0 - sg * sg);
    const double phi = cant_.value(sc);
    const double cp = std::cos(psi), sp = std::sin(psi);
    const Eigen::Vector3d xi(cg * cp, cg * sp, sg);
    const Eigen::Vector3d eta0(-sp, cp, 0.0);          // ẑ × ξ / |ẑ × ξ|
    const Eigen::Vector3d zeta0(-sg * cp, -sg * sp, cg);  // ξ × η₀
    const double cf = std::cos(phi), sf = std::sin(phi);
    TrackFrame f;
    f.p_W = position(s_m);
    f.R_WT.col(0) = xi;
    f.R_WT.col(1) = cf * eta0 + sf * zeta0;  // rotation about ξ by φ (Eq. 4.12)
    f.R_WT.col(2) = -sf * eta0 + cf * zeta0;
    f.curvature = (s_m == sc) ? kappa_.value(sc) : 0.0;
    f.cant_rad = phi;
    return f;
}

Eigen::Vector3d CurvedTrack::angular_rate_per_length_W(double s_m) const {
    if (s_m < s_begin() || s_m > s_end()) return Eigen::Vector3d::Zero();
    const double psi = heading_rad(s_m);
    const double sg = grade_sin(s_m), cg = std::sqrt(1.0 - sg * sg);
    const double cp = std::cos(psi), sp = std::sin(psi);
    const Eigen::Vector3d xi(cg * cp, cg * sp, sg), eta0(-sp, cp, 0.0);
    const double dpsi = kappa_.value(s_m) / cg;
    const double dgamma = z_.second_derivative(s_m) / cg;
    const double dphi = cant_.derivative(s_m);
    return dpsi * Eigen::Vector3d::UnitZ() - dgamma * eta0 + dphi * xi;
}

double CurvedTrack::arc_length_of(const Eigen::Vector3d& p_W, double s_guess) const {
    double s = s_guess;
    for (int it = 0; it < 50; ++it) {
        const TrackFrame f = frame(s);
        const Eigen::Vector3d d = f.p_W - p_W;
        const Eigen::Vector3d t = f.tangent();
        const Eigen::Vector3d dt = angular_rate_per_length_W(s).cross(t);
        const double fval = d.dot(t);
        const double fder = 1.0 + d.dot(dt);
        if (!(std::abs(fder) > 1e-6))
            throw NumericalError(fmt::format("arc_length_of: singular Newton step at s = {} m (point {} m from "
                                             "the centre of curvature?)", s, d.norm()));
        const double step = fval / fder;
        s -= step;
        if (!std::isfinite(s)) break;
        if (std::abs(step) < 1e-12 * std::max(1.0, std::abs(s))) return s;
    }
    throw NumericalError(fmt::format("arc_length_of: Newton did not converge from s_guess = {} m for point "
                                     "({}, {}, {})", s_guess, p_W.x(), p_W.y(), p_W.z()));
}

CurvedTrack CurvedTrack::from_segments(const std::vector<Segment>& segments, double sample_step_m,
                                       double ode_step_m, double heading0_rad, Eigen::Vector3d origin_W,
                                       double s0_m) {
    if (segments.empty()) throw std::invalid_argument("CurvedTrack::from_segments: no segments");
    if (!(sample_step_m > 0.0) || !std::isfinite(sample_step_m))
        throw std::invalid_argument("CurvedTrack::from_segments: sample step must be > 0");
    const double eps = 1e-3 * sample_step_m;
    std::vector<TrackSample> table;
    std::vector<double> grades;  // dz/ds at every sample
    double s = s0_m, kappa_prev = 0.0, cant_prev = 0.0, z = origin_W.z();
    double grade_prev = segments.front().grade;  // the first segment needs no grade ramp
    for (std::size_t i = 0; i < segments.size(); ++i) {
        const Segment& g = segments[i];
        const double L = g.length_m;
        if (!(L > 4.0 * eps) || !std::isfinite(L))
            throw std::invalid_argument(fmt::format(
                "CurvedTrack::from_segments: segment {} length {} m must exceed {} m", i, L, 4.0 * eps));
        const double g0 = g.grade, g1 = g.grade_end.value_or(g.grade);
        if (!std::isfinite(g0) || !std::isfinite(g1) || !(std::abs(g0) < 1.0) || !(std::abs(g1) < 1.0))
            throw std::invalid_argument(fmt::format(
                "CurvedTrack::from_segments: segment {} grade {} .. {} must be finite with |dz/ds| < 1", i, g0, g1));
        double k0 = 0.0, k1 = 0.0;
        switch (g.kind) {
            case Segment::Kind::Straight: k0 = k1 = 0.0; break;
            case Segment::Kind::Arc: k0 = k1 = g.curvature_1pm; break;
            case Segment::Kind::Clothoid: k0 = kappa_prev; k1 = g.curvature_1pm; break;
        }
        const double c0 = cant_prev, c1 = g.cant_end_rad;
        // Grade over the segment: G(u) = g0 + (g1 − g0)·u/L for u ≥ eps, and on [0, eps] the linear
        // ramp from the previous segment's end grade to G(eps). z integrates it exactly (the grade
        // is linear on each piece, so the trapezoid rule is exact).
        auto grade_at = [&](double u) { return g0 + (g1 - g0) * u / L; };
        const double z_eps = z + 0.5 * eps * (grade_prev + grade_at(eps));
        auto elevation_at = [&](double u) {
            if (u <= eps) return z + u * grade_prev + 0.5 * u * u * (grade_at(eps) - grade_prev) / eps;
            return z_eps + g0 * (u - eps) + 0.5 * (g1 - g0) * (u * u - eps * eps) / L;
        };
        auto sample = [&](double u) {
            return TrackSample{s + u, k0 + (k1 - k0) * u / L, c0 + (c1 - c0) * u / L, elevation_at(u)};
        };
        std::vector<double> offsets;
        if (table.empty()) offsets.push_back(0.0);
        offsets.push_back(eps);  // a jump becomes the ramp [s, s + eps] from the previous end value;
                                 // a kink stays local to ±eps
        const int n = static_cast<int>(std::ceil(L / sample_step_m - 1e-9));
        for (int j = 1; j < n; ++j) offsets.push_back(L * j / n);
        offsets.push_back(L - eps);
        offsets.push_back(L);
        for (double u : offsets) {
            table.push_back(sample(u));
            grades.push_back(u == 0.0 ? grade_prev : grade_at(u));
        }
        s += L;
        z = elevation_at(L);
        kappa_prev = k1;
        cant_prev = c1;
        grade_prev = g1;
    }
    return CurvedTrack(std::move(table), std::move(grades), ode_step_m, heading0_rad, std::move(origin_W));
}

std::string CurvedTrack::describe() const {
    double kmax = 0.0, cmax = 0.0;
    for (double v : kappa_.values()) kmax = std::max(kmax, std::abs(v));
    for (double v : cant_.values()) cmax = std::max(cmax, std::abs(v));
    return fmt::format("curved track, s {:.1f}..{:.1f} m, {} samples, {} database points, heading0 {:.3f} deg, "
                       "min radius {}, max cant {:.4f} rad",
                       s_begin(), s_end(), kappa_.knots().size(), s_db_.size(), heading0_ * 180.0 / M_PI,
                       kmax > 0.0 ? fmt::format("{:.1f} m", 1.0 / kmax) : std::string("inf"), cmax);
}

}  // namespace railcosim::geometry
