// Shape-preserving monotone cubic Hermite interpolant (PCHIP; Fritsch & Carlson 1980, with the
// Fritsch–Butland weighted harmonic-mean slopes used by MATLAB's pchip). It stands in for the
// "cubic shape preserving spline" of the thesis (ch. 4 §4.2, Irvine [53]): on every interval the
// interpolant stays between the two data values, so a step in curvature or cant does not ring or
// overshoot, and linear data are reproduced exactly. C1 (the second derivative jumps at knots).
#pragma once

#include <cstddef>
#include <vector>

namespace railcosim::geometry {

class MonotoneCubicSpline {
public:
    // x strictly increasing, same size as y, at least 2 points, all finite; else
    // std::invalid_argument. Two points give the straight line.
    MonotoneCubicSpline(std::vector<double> x, std::vector<double> y);

    // Inside [x.front(), x.back()] the cubic; outside, the tangent line at the nearest end (C1).
    double value(double x) const;
    double derivative(double x) const;
    double second_derivative(double x) const;

    const std::vector<double>& knots() const { return x_; }
    const std::vector<double>& values() const { return y_; }
    const std::vector<double>& slopes() const { return d_; }

private:
    std::size_t interval(double x) const;  // k with x_[k] <= x < x_[k+1] (clamped)
    std::vector<double> x_, y_, d_;
};

// Cubic Hermite interpolant with GIVEN slopes d_k = dy/dx at the knots: on [x_k, x_k+1] the cubic
// with the end values and end slopes. C1; it reproduces every quadratic exactly when the slopes are
// the quadratic's own (used for piecewise-parabolic vertical profiles, where the monotone spline
// would flatten the crest of a summit curve). No clamping: it may leave [y_k, y_k+1], as a parabola
// with its vertex inside an interval must. Outside [x.front(), x.back()] the end tangent line.
class CubicHermiteSpline {
public:
    // Same checks as MonotoneCubicSpline, and dydx.size() == x.size(), all finite; else
    // std::invalid_argument.
    CubicHermiteSpline(std::vector<double> x, std::vector<double> y, std::vector<double> dydx);

    double value(double x) const;
    double derivative(double x) const;
    double second_derivative(double x) const;  // piecewise linear; 0 outside the knots

    const std::vector<double>& knots() const { return x_; }
    const std::vector<double>& values() const { return y_; }
    const std::vector<double>& slopes() const { return d_; }

private:
    std::size_t interval(double x) const;
    std::vector<double> x_, y_, d_;
};

}  // namespace railcosim::geometry
