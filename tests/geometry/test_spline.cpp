#include "geometry/spline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

using railcosim::geometry::MonotoneCubicSpline;

TEST(MonotoneCubicSpline, InterpolatesKnotsExactly) {
    const std::vector<double> x{0.0, 1.0, 2.5, 4.0, 7.0}, y{1.0, 3.0, 2.0, 2.0, -1.0};
    MonotoneCubicSpline sp(x, y);
    for (std::size_t i = 0; i < x.size(); ++i) EXPECT_DOUBLE_EQ(sp.value(x[i]), y[i]);
}

TEST(MonotoneCubicSpline, NoOvershootAtCurvatureStep) {
    // A curvature step from straight (0) to R = 500 m, as an unsmoothed table would give.
    std::vector<double> x, y;
    for (int i = 0; i <= 20; ++i) {
        x.push_back(10.0 * i);
        y.push_back(i < 10 ? 0.0 : 1.0 / 500.0);
    }
    MonotoneCubicSpline sp(x, y);
    double prev = -1.0;
    for (double s = -0.0; s <= 200.0; s += 0.01) {
        const double v = sp.value(s);
        EXPECT_GE(v, 0.0) << "s = " << s;
        EXPECT_LE(v, 1.0 / 500.0) << "s = " << s;
        EXPECT_GE(v, prev - 1e-18) << "not monotone at s = " << s;
        prev = v;
    }
    // Flat parts stay flat (no ringing away from the step).
    EXPECT_EQ(sp.value(45.0), 0.0);
    EXPECT_EQ(sp.value(150.0), 1.0 / 500.0);
}

TEST(MonotoneCubicSpline, ReproducesLinearDataExactly) {
    const std::vector<double> x{-3.0, -1.0, 0.5, 0.7, 4.0, 10.0};
    std::vector<double> y;
    for (double v : x) y.push_back(2.5 * v - 1.25);
    MonotoneCubicSpline sp(x, y);
    for (double s = -3.0; s <= 10.0; s += 0.037) {
        EXPECT_NEAR(sp.value(s), 2.5 * s - 1.25, 1e-12) << s;
        EXPECT_NEAR(sp.derivative(s), 2.5, 1e-12) << s;
        EXPECT_NEAR(sp.second_derivative(s), 0.0, 1e-10) << s;
    }
    // Linear continuation outside the data.
    EXPECT_NEAR(sp.value(12.0), 2.5 * 12.0 - 1.25, 1e-12);
    EXPECT_NEAR(sp.value(-5.0), 2.5 * -5.0 - 1.25, 1e-12);
}

TEST(MonotoneCubicSpline, DerivativesConsistentWithValue) {
    const std::vector<double> x{0.0, 1.0, 2.0, 3.5, 5.0}, y{0.0, 0.5, 2.0, 2.2, 4.0};
    MonotoneCubicSpline sp(x, y);
    const double h = 1e-5;
    for (double s = 0.1; s < 4.9; s += 0.13) {
        EXPECT_NEAR(sp.derivative(s), (sp.value(s + h) - sp.value(s - h)) / (2 * h), 1e-7) << s;
        EXPECT_NEAR(sp.second_derivative(s), (sp.derivative(s + h) - sp.derivative(s - h)) / (2 * h), 1e-5) << s;
    }
}

TEST(MonotoneCubicSpline, RejectsBadInput) {
    EXPECT_THROW(MonotoneCubicSpline({0.0}, {1.0}), std::invalid_argument);
    EXPECT_THROW(MonotoneCubicSpline({0.0, 1.0}, {1.0}), std::invalid_argument);
    EXPECT_THROW(MonotoneCubicSpline({0.0, 1.0, 1.0}, {1.0, 2.0, 3.0}), std::invalid_argument);
    EXPECT_THROW(MonotoneCubicSpline({0.0, 2.0, 1.0}, {1.0, 2.0, 3.0}), std::invalid_argument);
    EXPECT_THROW(MonotoneCubicSpline({0.0, 1.0}, {1.0, std::numeric_limits<double>::quiet_NaN()}),
                 std::invalid_argument);
}

TEST(CubicHermiteSpline, ReproducesAParabolaWithItsSlopesIncludingTheVertex) {
    using railcosim::geometry::CubicHermiteSpline;
    // y = 1 + 0.2 x − 0.05 x²: vertex at x = 2, inside the interval [0, 3] (no clamping to [y0, y1]).
    auto y = [](double x) { return 1.0 + 0.2 * x - 0.05 * x * x; };
    auto dy = [](double x) { return 0.2 - 0.1 * x; };
    const std::vector<double> x{0.0, 3.0, 3.5, 7.0};
    std::vector<double> v, d;
    for (double xi : x) v.push_back(y(xi)), d.push_back(dy(xi));
    const CubicHermiteSpline sp(x, v, d);
    for (double s = 0.0; s <= 7.0; s += 0.01) {
        EXPECT_NEAR(sp.value(s), y(s), 1e-14) << s;
        EXPECT_NEAR(sp.derivative(s), dy(s), 1e-14) << s;
        EXPECT_NEAR(sp.second_derivative(s), -0.1, 1e-13) << s;
    }
    EXPECT_GT(sp.value(2.0), std::max(v[0], v[1]));  // the vertex is above both knot values
    EXPECT_THROW(CubicHermiteSpline({0.0, 1.0}, {0.0, 1.0}, {0.0}), std::invalid_argument);
    EXPECT_THROW(CubicHermiteSpline({0.0, 1.0}, {0.0, 1.0}, {0.0, std::numeric_limits<double>::infinity()}),
                 std::invalid_argument);
}
