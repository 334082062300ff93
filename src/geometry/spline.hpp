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

}  // namespace railcosim::geometry
