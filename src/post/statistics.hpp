// Contact-force statistics over an analysis window (EN 50318 / EN 50367 quantities).
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

namespace railcosim::post {

struct ContactForceStatistics {
    double mean_N;      // Fm, of the filtered force
    double std_N;       // sigma, population standard deviation (divide by n)
    double stat_max_N;  // Fm + 3 sigma
    double stat_min_N;  // Fm - 3 sigma
    double max_N;       // actual extremes of the filtered force
    double min_N;
    double loss_of_contact_percent;  // % of samples of the RAW force that are <= 0
    std::size_t samples;
};

// filtered_N and raw_N are the samples inside the analysis window (same length, uniform time
// sampling, so a share of samples is a share of time).
// Throws std::invalid_argument on empty input, different lengths or non-finite samples.
ContactForceStatistics contact_force_statistics(const std::vector<double>& filtered_N,
                                                const std::vector<double>& raw_N);

// Indices [first, last) of the samples whose position lies in the closed interval
// [from_m, to_m]; positions must be non-decreasing. Returns an empty range (first == last) when
// no sample falls inside. Throws std::invalid_argument on from_m > to_m, non-finite bounds or
// decreasing positions.
std::pair<std::size_t, std::size_t> window_indices(const std::vector<double>& position_m,
                                                   double from_m, double to_m);

}  // namespace railcosim::post
