#include "post/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace railcosim::post {

ContactForceStatistics contact_force_statistics(const std::vector<double>& filtered_N,
                                                const std::vector<double>& raw_N) {
    if (filtered_N.empty()) throw std::invalid_argument("contact force statistics: empty analysis window");
    if (filtered_N.size() != raw_N.size())
        throw std::invalid_argument(fmt::format(
            "contact force statistics: filtered ({}) and raw ({}) force differ in length",
            filtered_N.size(), raw_N.size()));
    for (std::size_t i = 0; i < filtered_N.size(); ++i)
        if (!std::isfinite(filtered_N[i]) || !std::isfinite(raw_N[i]))
            throw std::invalid_argument(
                fmt::format("contact force statistics: sample {} is not finite", i));

    const auto n = static_cast<double>(filtered_N.size());
    ContactForceStatistics s{};
    s.samples = filtered_N.size();

    // Two passes: the centred sum of squares avoids the cancellation of E[x^2] - E[x]^2
    // (a ~100 N mean with a ~30 N spread).
    double sum = 0.0;
    for (double v : filtered_N) sum += v;
    s.mean_N = sum / n;
    double ss = 0.0;
    for (double v : filtered_N) ss += (v - s.mean_N) * (v - s.mean_N);
    s.std_N = std::sqrt(ss / n);
    s.stat_max_N = s.mean_N + 3.0 * s.std_N;
    s.stat_min_N = s.mean_N - 3.0 * s.std_N;

    const auto [lo, hi] = std::minmax_element(filtered_N.begin(), filtered_N.end());
    s.min_N = *lo;
    s.max_N = *hi;

    // Loss of contact is judged on the unfiltered force: filtering smears short zero-force
    // intervals away (standards.md, processing conventions).
    const auto lost = std::count_if(raw_N.begin(), raw_N.end(), [](double v) { return v <= 0.0; });
    s.loss_of_contact_percent = 100.0 * static_cast<double>(lost) / n;
    return s;
}

std::pair<std::size_t, std::size_t> window_indices(const std::vector<double>& position_m,
                                                   double from_m, double to_m) {
    if (!std::isfinite(from_m) || !std::isfinite(to_m) || from_m > to_m)
        throw std::invalid_argument(
            fmt::format("analysis window [{} m, {} m] is not a finite interval", from_m, to_m));
    for (std::size_t i = 1; i < position_m.size(); ++i)
        if (!(position_m[i] >= position_m[i - 1]))
            throw std::invalid_argument(fmt::format(
                "analysis window: positions must be non-decreasing (sample {}: {} m after {} m)", i,
                position_m[i], position_m[i - 1]));
    const auto first = std::lower_bound(position_m.begin(), position_m.end(), from_m);
    const auto last = std::upper_bound(first, position_m.end(), to_m);
    return {static_cast<std::size_t>(first - position_m.begin()),
            static_cast<std::size_t>(last - position_m.begin())};
}

}  // namespace railcosim::post
