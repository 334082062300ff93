#include "geometry/spline.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace railcosim::geometry {

namespace {

void check_knots(const std::vector<double>& x, const std::vector<double>& y, const char* who) {
    const std::size_t n = x.size();
    if (n != y.size())
        throw std::invalid_argument(std::string(who) + ": x and y differ in size (" + std::to_string(n) + " vs " +
                                    std::to_string(y.size()) + ")");
    if (n < 2) throw std::invalid_argument(std::string(who) + ": needs at least 2 points");
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
            throw std::invalid_argument(std::string(who) + ": non-finite data at index " + std::to_string(i));
        if (i > 0 && !(x[i] > x[i - 1]))
            throw std::invalid_argument(std::string(who) + ": x not strictly increasing at index " +
                                        std::to_string(i));
    }
}

std::size_t find_interval(const std::vector<double>& x, double v) {
    auto it = std::upper_bound(x.begin(), x.end(), v);
    std::size_t k = (it == x.begin()) ? 0 : static_cast<std::size_t>(it - x.begin()) - 1;
    return std::min(k, x.size() - 2);
}

// One-sided three-point end slope, made shape preserving (Moler, "Numerical Computing with
// MATLAB", pchip end conditions).
double end_slope(double h0, double h1, double del0, double del1) {
    double d = ((2.0 * h0 + h1) * del0 - h0 * del1) / (h0 + h1);
    if (std::signbit(d) != std::signbit(del0) || del0 == 0.0) {
        d = 0.0;
    } else if (std::signbit(del0) != std::signbit(del1) && std::abs(d) > std::abs(3.0 * del0)) {
        d = 3.0 * del0;
    }
    return d;
}

// The cubic Hermite piece on [x_k, x_k+1] through (y_k, d_k), (y_k+1, d_k+1) in power form about
// x_k: y_k + dx (d_k + dx (c2 + dx c3)), dx = x − x_k.
struct HermitePiece {
    double dx, y0, d0, c2, c3;
};

HermitePiece hermite_piece(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& d,
                           std::size_t k, double v) {
    const double h = x[k + 1] - x[k], dx = v - x[k];
    const double del = (y[k + 1] - y[k]) / h;
    const double c2 = (3.0 * del - 2.0 * d[k] - d[k + 1]) / h;
    const double c3 = (d[k] + d[k + 1] - 2.0 * del) / (h * h);
    return {dx, y[k], d[k], c2, c3};
}

double piece_value(const HermitePiece& p) { return p.y0 + p.dx * (p.d0 + p.dx * (p.c2 + p.dx * p.c3)); }

}  // namespace

MonotoneCubicSpline::MonotoneCubicSpline(std::vector<double> x, std::vector<double> y)
    : x_(std::move(x)), y_(std::move(y)) {
    check_knots(x_, y_, "MonotoneCubicSpline");
    const std::size_t n = x_.size();
    std::vector<double> h(n - 1), del(n - 1);
    for (std::size_t k = 0; k + 1 < n; ++k) {
        h[k] = x_[k + 1] - x_[k];
        del[k] = (y_[k + 1] - y_[k]) / h[k];
    }
    d_.assign(n, 0.0);
    if (n == 2) {
        d_[0] = d_[1] = del[0];
        return;
    }
    for (std::size_t k = 1; k + 1 < n; ++k) {
        const double a = del[k - 1], b = del[k];
        if (a == 0.0 || b == 0.0 || std::signbit(a) != std::signbit(b)) {
            d_[k] = 0.0;  // local extremum or flat: zero slope, no overshoot
        } else if (a == b) {
            d_[k] = a;    // exact for linear data
        } else {
            const double w1 = 2.0 * h[k] + h[k - 1], w2 = h[k] + 2.0 * h[k - 1];
            d_[k] = (w1 + w2) / (w1 / a + w2 / b);
        }
    }
    d_[0] = (del[0] == del[1]) ? del[0] : end_slope(h[0], h[1], del[0], del[1]);
    d_[n - 1] = (del[n - 2] == del[n - 3]) ? del[n - 2] : end_slope(h[n - 2], h[n - 3], del[n - 2], del[n - 3]);
}

std::size_t MonotoneCubicSpline::interval(double x) const { return find_interval(x_, x); }

double MonotoneCubicSpline::value(double x) const {
    if (x <= x_.front()) return y_.front() + d_.front() * (x - x_.front());
    if (x >= x_.back()) return y_.back() + d_.back() * (x - x_.back());
    const std::size_t k = interval(x);
    const double v = piece_value(hermite_piece(x_, y_, d_, k, x));
    // The PCHIP slopes keep the cubic between y_k and y_k+1; the clamp only removes rounding.
    return std::clamp(v, std::min(y_[k], y_[k + 1]), std::max(y_[k], y_[k + 1]));
}

double MonotoneCubicSpline::derivative(double x) const {
    if (x <= x_.front()) return d_.front();
    if (x >= x_.back()) return d_.back();
    const std::size_t k = interval(x);
    const double h = x_[k + 1] - x_[k], t = (x - x_[k]) / h;
    const double t2 = t * t;
    return ((6 * t2 - 6 * t) * (y_[k] - y_[k + 1])) / h + (3 * t2 - 4 * t + 1) * d_[k] + (3 * t2 - 2 * t) * d_[k + 1];
}

double MonotoneCubicSpline::second_derivative(double x) const {
    if (x < x_.front() || x > x_.back()) return 0.0;
    const std::size_t k = interval(x);
    const double h = x_[k + 1] - x_[k], t = (x - x_[k]) / h;
    return ((12 * t - 6) * (y_[k] - y_[k + 1])) / (h * h) + ((6 * t - 4) * d_[k] + (6 * t - 2) * d_[k + 1]) / h;
}


CubicHermiteSpline::CubicHermiteSpline(std::vector<double> x, std::vector<double> y, std::vector<double> dydx)
    : x_(std::move(x)), y_(std::move(y)), d_(std::move(dydx)) {
    check_knots(x_, y_, "CubicHermiteSpline");
    if (d_.size() != x_.size())
        throw std::invalid_argument("CubicHermiteSpline: " + std::to_string(d_.size()) + " slopes for " +
                                    std::to_string(x_.size()) + " knots");
    for (std::size_t i = 0; i < d_.size(); ++i)
        if (!std::isfinite(d_[i]))
            throw std::invalid_argument("CubicHermiteSpline: non-finite slope at index " + std::to_string(i));
}

std::size_t CubicHermiteSpline::interval(double x) const { return find_interval(x_, x); }

double CubicHermiteSpline::value(double x) const {
    if (x <= x_.front()) return y_.front() + d_.front() * (x - x_.front());
    if (x >= x_.back()) return y_.back() + d_.back() * (x - x_.back());
    return piece_value(hermite_piece(x_, y_, d_, interval(x), x));
}

double CubicHermiteSpline::derivative(double x) const {
    if (x <= x_.front()) return d_.front();
    if (x >= x_.back()) return d_.back();
    const HermitePiece p = hermite_piece(x_, y_, d_, interval(x), x);
    return p.d0 + p.dx * (2.0 * p.c2 + 3.0 * p.dx * p.c3);
}

double CubicHermiteSpline::second_derivative(double x) const {
    if (x < x_.front() || x > x_.back()) return 0.0;
    const HermitePiece p = hermite_piece(x_, y_, d_, interval(x), x);
    return 2.0 * p.c2 + 6.0 * p.dx * p.c3;
}

}  // namespace railcosim::geometry
