#include "post/en50367.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace railcosim::post {

Supply parse_supply(const std::string& name) {
    if (name == "AC") return Supply::AC;
    if (name == "DC3kV") return Supply::DC3kV;
    if (name == "DC1.5kV") return Supply::DC1_5kV;
    throw std::invalid_argument(
        fmt::format("unknown supply system '{}'; allowed: AC, DC3kV, DC1.5kV", name));
}

std::string to_string(Supply s) {
    switch (s) {
        case Supply::AC: return "AC";
        case Supply::DC3kV: return "DC3kV";
        case Supply::DC1_5kV: return "DC1.5kV";
    }
    throw std::invalid_argument("invalid Supply value");
}

namespace {

double offset_N(Supply s) {
    switch (s) {
        case Supply::AC: return 70.0;
        case Supply::DC3kV: return 110.0;
        case Supply::DC1_5kV: return 140.0;
    }
    throw std::invalid_argument("invalid Supply value");
}

}  // namespace

double mean_force_target_N(double speed_kmh, Supply supply) {
    if (!std::isfinite(speed_kmh) || speed_kmh < 0.0)
        throw std::invalid_argument(fmt::format("speed must be finite and >= 0 km/h, got {}", speed_kmh));
    return 0.00097 * speed_kmh * speed_kmh + offset_N(supply);
}

En50367Assessment assess_en50367(const ContactForceStatistics& stats, double speed_kmh, Supply supply,
                                 double max_uplift_m, double uplift_limit_m) {
    if (!std::isfinite(max_uplift_m))
        throw std::invalid_argument("EN 50367 assessment: maximum uplift is not finite");
    if (!std::isfinite(uplift_limit_m) || uplift_limit_m <= 0.0)
        throw std::invalid_argument(
            fmt::format("EN 50367 assessment: uplift limit must be > 0 m, got {}", uplift_limit_m));

    En50367Assessment a{};
    a.mean_target_N = mean_force_target_N(speed_kmh, supply);
    a.mean_deviation_N = stats.mean_N - a.mean_target_N;
    const double fm = stats.mean_N;
    const std::string offset = fmt::format("{:g}", offset_N(supply));

    // Reading of the mean-force rule: standards.md gives only the curve ("target Fm"), no
    // tolerance band. EN 50367 uses this curve as the largest admissible mean force (a higher
    // mean wears the wire; too little force shows up in sigma < 0.3 Fm and in loss of contact),
    // so Fm passes when it does not exceed the curve. The same reading is applied to the DC
    // curves [S], which have the same form. The deviation Fm - target is reported as well.
    a.criteria.push_back({"mean contact force Fm",
                          fmt::format("Fm <= 0.00097 v^2 + {} N ({}; EN 50367 curve read as upper bound)",
                                      offset, to_string(supply)),
                          fm, a.mean_target_N, fm <= a.mean_target_N});
    a.criteria.push_back({"standard deviation sigma", "sigma < 0.3 Fm (EN 50367)", stats.std_N, 0.3 * fm,
                          stats.std_N < 0.3 * fm});
    a.criteria.push_back({"maximum contact force Fmax", "Fmax < 350 N (EN 50367)", stats.max_N, 350.0,
                          stats.max_N < 350.0});
    a.criteria.push_back({"contact wire uplift at steady arm",
                          fmt::format("uplift <= {:g} mm (EN 50367, design-specific limit)",
                                      uplift_limit_m * 1000.0),
                          max_uplift_m, uplift_limit_m, max_uplift_m <= uplift_limit_m});

    a.pass = true;
    for (const auto& c : a.criteria) a.pass = a.pass && c.pass;
    return a;
}

}  // namespace railcosim::post
