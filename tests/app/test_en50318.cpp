// EN 50318:2002 step 1: the reference case at 250 and 300 km/h must give every contact-force
// statistic inside the standard's acceptance ranges (thesis Table 11.1,
// ../shared/data/en50318-2002.md). This runs `railcosim validate en50318 --json`, the command an
// engineer runs, on the example cases examples/en50318/{250,300}kmh.yaml.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

TEST(En50318, ReferenceCaseInsideAcceptanceRangesAtBothSpeeds) {
    const std::string out = (std::filesystem::temp_directory_path() / ("railcosim-en50318-" + std::to_string(::getpid()))).string();
    const auto r = railcosim::test::run_cli("validate en50318 --json --examples " + railcosim::test::source("examples") + " -o " + out);
    ASSERT_FALSE(r.out.empty()) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    for (const char* speed : {"250kmh", "300kmh"}) {
        ASSERT_TRUE(j.contains(speed)) << r.out;
        ASSERT_EQ(j[speed]["quantities"].size(), 8u);
        for (const auto& q : j[speed]["quantities"]) {
            const double lo = q["range"][0], hi = q["range"][1], v = q["value"];
            EXPECT_TRUE(v >= lo && v <= hi) << speed << ": " << q["quantity"].get<std::string>() << " = " << v
                                            << " outside [" << lo << ", " << hi << "]";
            EXPECT_EQ(q["pass"].get<bool>(), v >= lo && v <= hi);
        }
    }
    EXPECT_TRUE(j["pass"].get<bool>());
    EXPECT_EQ(r.status, 0);
}
