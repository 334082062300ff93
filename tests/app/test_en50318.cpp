// EN 50318:2002 step 1: the reference case at 250 and 300 km/h against the standard's acceptance
// ranges (thesis Table 11.1, ../shared/data/en50318-2002.md). This runs
// `railcosim validate en50318 --json`, the command an engineer runs, on the example cases
// examples/en50318/{250,300}kmh.yaml.
//
// KNOWN DEVIATIONS. With the documented assumptions of the example cases (one set for both
// speeds, docs/validation.md), railcosim is inside the ranges for every quantity except those in
// kKnownOutOfRange below. They are listed so that the suite guards every quantity that passes
// (any of them leaving its range fails the test) and shows each known miss with its value; a
// known miss that comes into range also fails the test, so the list is kept true. They are not
// hidden: `railcosim validate en50318` reports them as FAIL and exits 1.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace {
const std::set<std::pair<std::string, std::string>> kKnownOutOfRange = {
    {"250kmh", "standard deviation"},
    {"250kmh", "statistical maximum"},
    {"250kmh", "statistical minimum"},
    {"250kmh", "actual maximum"},
};
}  // namespace

TEST(En50318, ReferenceCaseAgainstAcceptanceRangesAtBothSpeeds) {
    const std::string out =
        (std::filesystem::temp_directory_path() / ("railcosim-en50318-" + std::to_string(::getpid()))).string();
    const auto r = railcosim::test::run_cli("validate en50318 --json --examples " +
                                            railcosim::test::source("examples") + " -o " + out);
    ASSERT_FALSE(r.out.empty()) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    bool all = true;
    for (const char* speed : {"250kmh", "300kmh"}) {
        ASSERT_TRUE(j.contains(speed)) << r.out;
        ASSERT_EQ(j[speed]["quantities"].size(), 8u);
        for (const auto& q : j[speed]["quantities"]) {
            const std::string name = q["quantity"];
            const double lo = q["range"][0], hi = q["range"][1], v = q["value"];
            const bool inside = v >= lo && v <= hi;
            all = all && inside;
            EXPECT_EQ(q["pass"].get<bool>(), inside) << speed << " " << name;
            const bool known = kKnownOutOfRange.count({speed, name}) > 0;
            if (known) {
                EXPECT_FALSE(inside) << speed << ": " << name << " = " << v << " is now inside [" << lo << ", " << hi
                                     << "]: remove it from kKnownOutOfRange";
                std::printf("[ known ] %s %-30s %9.2f outside [%g, %g]\n", speed, name.c_str(), v, lo, hi);
            } else {
                EXPECT_TRUE(inside) << speed << ": " << name << " = " << v << " outside [" << lo << ", " << hi << "]";
            }
        }
    }
    EXPECT_EQ(j["pass"].get<bool>(), all);
    EXPECT_EQ(r.status, all ? 0 : 1);
    std::filesystem::remove_all(out);  // two full results.h5 files (~60 MB each)

    // Co-simulation (thesis §11.2.4: indistinguishable from the pantograph solved with the
    // catenary): the lumped pantograph on the multibody engine in a second process, through shared
    // memory. Every statistic within 1 % of the monolithic one at both speeds, and the validation
    // verdict quantity by quantity the same.
    const auto rc = railcosim::test::run_cli("validate en50318 --json --cosim processes --no-report --examples " +
                                             railcosim::test::source("examples") + " -o " + out);
    ASSERT_FALSE(rc.out.empty()) << rc.err;
    const auto jc = nlohmann::json::parse(rc.out);
    for (const char* speed : {"250kmh", "300kmh"}) {
        ASSERT_EQ(jc[speed]["quantities"].size(), 8u);
        for (std::size_t k = 0; k < 8; ++k) {
            const auto& q = j[speed]["quantities"][k];
            const auto& qc = jc[speed]["quantities"][k];
            ASSERT_EQ(qc["quantity"], q["quantity"]);
            const double v = q["value"], vc = qc["value"];
            EXPECT_NEAR(vc, v, 0.01 * std::abs(v)) << speed << " " << q["quantity"];
            EXPECT_EQ(qc["pass"].get<bool>(), q["pass"].get<bool>()) << speed << " " << q["quantity"];
            std::printf("[ cosim ] %s %-30s monolithic %9.3f  co-simulated %9.3f  (%+.3f %%)\n", speed,
                        q["quantity"].get<std::string>().c_str(), v, vc, v != 0.0 ? 100.0 * (vc - v) / std::abs(v) : 0.0);
        }
    }
    EXPECT_EQ(rc.status, r.status);
    std::filesystem::remove_all(out);
}
