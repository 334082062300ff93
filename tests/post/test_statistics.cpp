#include "post/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

using namespace railcosim::post;

TEST(Statistics, SineHasStdAOverSqrt2) {
    const double A = 30.0, offset = 115.0;
    const std::size_t n = 1000;  // 10 whole periods of 100 samples
    std::vector<double> f(n);
    for (std::size_t i = 0; i < n; ++i) f[i] = offset + A * std::sin(2.0 * std::numbers::pi * static_cast<double>(i) / 100.0);
    const auto s = contact_force_statistics(f, f);
    EXPECT_EQ(s.samples, n);
    EXPECT_NEAR(s.mean_N, offset, 1e-10);
    EXPECT_NEAR(s.std_N, A / std::sqrt(2.0), 1e-10);
    EXPECT_NEAR(s.stat_max_N, offset + 3.0 * A / std::sqrt(2.0), 1e-9);
    EXPECT_NEAR(s.stat_min_N, offset - 3.0 * A / std::sqrt(2.0), 1e-9);
    EXPECT_NEAR(s.max_N, offset + A, 1e-10);  // sample 25 is the crest
    EXPECT_NEAR(s.min_N, offset - A, 1e-10);
    EXPECT_EQ(s.loss_of_contact_percent, 0.0);
}

TEST(Statistics, PopulationStandardDeviation) {
    const std::vector<double> f = {1.0, 2.0, 3.0, 4.0};
    const auto s = contact_force_statistics(f, f);
    EXPECT_DOUBLE_EQ(s.mean_N, 2.5);
    EXPECT_DOUBLE_EQ(s.std_N, std::sqrt(1.25));  // divide by n, not n-1
    EXPECT_EQ(s.max_N, 4.0);
    EXPECT_EQ(s.min_N, 1.0);
}

TEST(Statistics, LargeOffsetDoesNotLoseTheSpread) {
    std::vector<double> f;
    for (int i = 0; i < 1000; ++i) f.push_back(1e9 + (i % 2 == 0 ? 1.0 : -1.0));
    const auto s = contact_force_statistics(f, f);
    EXPECT_NEAR(s.std_N, 1.0, 1e-6);
}

TEST(Statistics, LossOfContactCountsRawSamplesAtOrBelowZero) {
    // Filtered force stays positive; loss of contact is judged on the raw force only.
    const std::vector<double> filtered(10, 100.0);
    const std::vector<double> raw = {50.0, 0.0, -0.0, 20.0, 1e-9, -3.0, 80.0, 90.0, 100.0, 110.0};
    const auto s = contact_force_statistics(filtered, raw);
    EXPECT_DOUBLE_EQ(s.loss_of_contact_percent, 30.0);  // 0, -0, -3
    EXPECT_EQ(s.min_N, 100.0);                          // extremes come from the filtered force
    const auto none = contact_force_statistics(raw, filtered);
    EXPECT_EQ(none.loss_of_contact_percent, 0.0);
}

TEST(Statistics, RejectsBadInput) {
    EXPECT_THROW(contact_force_statistics({}, {}), std::invalid_argument);
    EXPECT_THROW(contact_force_statistics({1.0, 2.0}, {1.0}), std::invalid_argument);
    EXPECT_THROW(contact_force_statistics({1.0, std::nan("")}, {1.0, 1.0}), std::invalid_argument);
    EXPECT_THROW(contact_force_statistics({1.0, 1.0}, {1.0, INFINITY}), std::invalid_argument);
}

TEST(WindowIndices, EdgesAreInclusive) {
    const std::vector<double> x = {0.0, 10.0, 20.0, 30.0, 40.0, 50.0};
    EXPECT_EQ(window_indices(x, 10.0, 40.0), std::make_pair(std::size_t{1}, std::size_t{5}));
    EXPECT_EQ(window_indices(x, 9.999, 40.001), std::make_pair(std::size_t{1}, std::size_t{5}));
    EXPECT_EQ(window_indices(x, 10.001, 39.999), std::make_pair(std::size_t{2}, std::size_t{4}));
    EXPECT_EQ(window_indices(x, -100.0, 100.0), std::make_pair(std::size_t{0}, std::size_t{6}));
    EXPECT_EQ(window_indices(x, 20.0, 20.0), std::make_pair(std::size_t{2}, std::size_t{3}));
}

TEST(WindowIndices, EmptyWindows) {
    const std::vector<double> x = {0.0, 10.0, 20.0};
    auto [a, b] = window_indices(x, 21.0, 30.0);
    EXPECT_EQ(a, b);
    std::tie(a, b) = window_indices(x, -5.0, -1.0);
    EXPECT_EQ(a, b);
    std::tie(a, b) = window_indices(x, 11.0, 19.0);
    EXPECT_EQ(a, b);
    std::tie(a, b) = window_indices({}, 0.0, 1.0);
    EXPECT_EQ(a, 0u);
    EXPECT_EQ(b, 0u);
}

TEST(WindowIndices, RepeatedPositionsAllIncluded) {
    const std::vector<double> x = {0.0, 10.0, 10.0, 20.0, 20.0, 30.0};
    EXPECT_EQ(window_indices(x, 10.0, 20.0), std::make_pair(std::size_t{1}, std::size_t{5}));
}

TEST(WindowIndices, RejectsBadInput) {
    const std::vector<double> x = {0.0, 10.0, 20.0};
    EXPECT_THROW(window_indices(x, 20.0, 10.0), std::invalid_argument);
    EXPECT_THROW(window_indices(x, std::nan(""), 10.0), std::invalid_argument);
    EXPECT_THROW(window_indices({0.0, 20.0, 10.0}, 0.0, 30.0), std::invalid_argument);
    EXPECT_THROW(window_indices({0.0, std::nan(""), 10.0}, 0.0, 30.0), std::invalid_argument);
}
