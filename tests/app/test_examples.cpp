// The example cases run end to end (DESIGN.md §3, "examples are documentation").
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

using railcosim::test::run_cli;
using railcosim::test::slurp;
using railcosim::test::source;

// The 2015 benchmark catenary with the benchmark pantograph at 300 km/h
// (../shared/data/catenaries-and-pantographs.md §1): its static force is set so that the mean
// contact force is the EN 50367 target 0.00097·300² + 70 = 157.3 N, within 1 N (the bar).
TEST(Examples, BenchmarkCatenaryMeanForceIsTheEn50367Target) {
    const std::string dir =
        (std::filesystem::temp_directory_path() / ("railcosim-bench-example-" + std::to_string(::getpid()))).string();
    const auto r = run_cli("run " + source("examples/benchmark/benchmark-300kmh.yaml") + " -q --no-report -o " + dir);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(slurp(dir + "/summary.json"));
    ASSERT_TRUE(j["complete"].get<bool>());
    const auto& p = j["pantographs"][0];
    EXPECT_NEAR(p["mean_N"].get<double>(), 157.3, 1.0);
    EXPECT_EQ(p["loss_of_contact_percent"].get<double>(), 0.0);
    EXPECT_TRUE(p["en50367"]["pass"].get<bool>());
    std::filesystem::remove_all(dir);
}
