// The LN2 overlap (thesis §13.5; examples/ln2-overlap/single-overlap.yaml): tensioning sections
// with three-span overlaps, the one studied (sections 1–2) at 918–1080 m, the Faiveley CX pantograph at 300 km/h, run through
// the overlap (850–1150 m; the example runs 432–1350 m).
//
//  * Two simultaneous contacts on the strip through the transition, and their sum is the strip's
//    contact force (§13.5.2: "establishing two contacts on the same strip"); contact with the
//    outgoing wire ends inside the overlap, contact with the incoming one begins inside it.
//  * The same run with the pantograph solved together with the catenary (--cosim none) agrees with
//    the co-simulated one. The CX pantograph's first stage is very soft (k1 = 1 N/m, head
//    compliance ~1 m/N); a defect of the static start used to start that run with 1.9 MN of
//    contact force (a converged start force replaced by its bracket's midpoint) and diverge.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"

using railcosim::test::run_cli;
using railcosim::test::slurp;
using railcosim::test::source;

namespace {

// The example with the pantograph run from 850 to 1150 m and the window on the overlap's spans.
std::string short_case(const std::string& dir) {
    std::string text = slurp(source("examples/ln2-overlap/single-overlap.yaml"));
    auto replace = [&](const std::string& from, const std::string& to) {
        const auto at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        if (at != std::string::npos) text.replace(at, from.size(), to);
    };
    replace("start_position: \"432 m\"", "start_position: \"850 m\"");
    replace("end_position: \"1350 m\"", "end_position: \"1150 m\"");
    replace("window: { from: \"756 m\", to: \"1296 m\" }", "window: { from: \"900 m\", to: \"1100 m\" }");
    std::filesystem::create_directories(dir);
    const std::string path = dir + "/ln2-short.yaml";
    std::ofstream(path) << text;
    return path;
}

std::vector<std::vector<double>> columns(const std::string& csv_path, std::size_t n) {
    std::vector<std::vector<double>> cols(n);
    std::istringstream in(slurp(csv_path));
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
        std::istringstream row(line);
        std::vector<double> v(n);
        char comma = 0;
        bool ok = true;
        for (std::size_t i = 0; i < n && ok; ++i) ok = static_cast<bool>(row >> v[i]) && (i + 1 == n || (row >> comma));
        if (!ok) continue;
        for (std::size_t i = 0; i < n; ++i) cols[i].push_back(v[i]);
    }
    return cols;
}

}  // namespace

TEST(Ln2Overlap, TwoContactsOnTheStripThroughTheOverlapAndTheMonolithicRunAgrees) {
    const std::string base = (std::filesystem::temp_directory_path() / "railcosim-ln2-overlap").string();
    std::filesystem::remove_all(base);
    const std::string kase = short_case(base);
    auto cosim = std::async(std::launch::async, [&] {
        return run_cli("run " + kase + " -q --no-report -o " + base + "/cosim");
    });
    auto mono = std::async(std::launch::async, [&] {
        return run_cli("run " + kase + " -q --no-report --cosim none -o " + base + "/mono");
    });
    const auto rc = cosim.get(), rm = mono.get();
    ASSERT_EQ(rc.status, 0) << rc.err;
    ASSERT_EQ(rm.status, 0) << rm.err;

    // Per-wire channels of the co-simulated run.
    const std::string p = "pantographs/cx/";
    const auto e = run_cli("export " + base + "/cosim --channels " + p + "position," + p + "wires/section1/in_contact," + p +
                           "wires/section2/in_contact," + p + "wires/section1/force_raw," + p +
                           "wires/section2/force_raw," + p + "force_raw -o " + base + "/wires.csv");
    ASSERT_EQ(e.status, 0) << e.err;
    const auto c = columns(base + "/wires.csv", 6);
    const auto& pos = c[0];
    ASSERT_GT(pos.size(), 1000u);
    const double overlap_from = 918.0, overlap_to = 1080.0;  // supports 19–22 of the grid (17–20 spans × 54 m)
    double both_from = 1e9, both_to = -1e9, last1 = -1e9, first2 = 1e9, worst_sum = 0.0;
    int both = 0;
    for (std::size_t i = 0; i < pos.size(); ++i) {
        const bool on1 = c[1][i] > 0.0, on2 = c[2][i] > 0.0;
        if (on1 && on2) {
            ++both;
            both_from = std::min(both_from, pos[i]);
            both_to = std::max(both_to, pos[i]);
        }
        if (on1) last1 = std::max(last1, pos[i]);
        if (on2) first2 = std::min(first2, pos[i]);
        worst_sum = std::max(worst_sum, std::abs(c[3][i] + c[4][i] - c[5][i]));
    }
    std::printf("[ info ] both wires on the strip: %d samples, %.2f–%.2f m; outgoing wire last touched at %.2f m, "
                "incoming first at %.2f m; |f1 + f2 − f| ≤ %.3g N\n", both, both_from, both_to, last1, first2, worst_sum);
    EXPECT_GT(both, 10) << "two simultaneous contacts through the transition";
    EXPECT_GT(both_from, overlap_from);
    EXPECT_LT(both_to, overlap_to);
    EXPECT_GT(last1, overlap_from);
    EXPECT_LT(last1, overlap_to) << "contact with the outgoing wire ends inside the overlap";
    EXPECT_GT(first2, overlap_from);
    EXPECT_LT(first2, overlap_to);
    EXPECT_LE(worst_sum, 1e-9 * 300.0);
    const auto sc = nlohmann::json::parse(slurp(base + "/cosim/summary.json"));
    ASSERT_EQ(sc["pantographs"][0]["wires"].size(), 3u);  // sections 1–3; the run does not reach section 3
    EXPECT_EQ(sc["pantographs"][0]["wires"][0]["name"], "section1");
    EXPECT_EQ(sc["pantographs"][0]["wires"][1]["name"], "section2");
    EXPECT_EQ(sc["pantographs"][0]["wires"][2]["contact_time_percent"].get<double>(), 0.0);

    // Monolithic against co-simulated: the start force is the pantograph's (not meganewtons), and
    // the window's statistics agree within 2 % (two integrators of the same lumped pantograph).
    const auto mono_force = columns(base + "/mono/contact_force_cx.csv", 4);
    ASSERT_FALSE(mono_force[2].empty());
    EXPECT_NEAR(mono_force[2][0], 152.0, 15.2) << "start force of the monolithic run";
    const auto sm = nlohmann::json::parse(slurp(base + "/mono/summary.json"));
    for (const char* key : {"mean_N", "std_N", "max_N"}) {
        const double a = sm["pantographs"][0][key].get<double>(), b = sc["pantographs"][0][key].get<double>();
        std::printf("[ info ] %-7s monolithic %8.3f  co-simulated %8.3f\n", key, a, b);
        EXPECT_NEAR(a, b, 0.02 * std::abs(b)) << key;
    }
    std::filesystem::remove_all(base);
}
