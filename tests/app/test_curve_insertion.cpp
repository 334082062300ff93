// The curve-insertion study of thesis §16.6.2 (examples/curve-insertion/, docs/curve-insertion.md),
// end to end: the benchmark catenary on straight track and on a 4000 m curve with 160 mm cross
// level, with stagger ±200 mm and (+200, 0) mm, the multibody pantograph co-simulated in-process.
//
// Checked against the thesis's findings (its results table is withheld; the statements are not):
//  * straight track: EN 50367 σ and maximum within their limits;
//  * 4000 m, ±200 mm: "both the maximum force and standard deviation increase exceeding the
//    standard limits", a negative statistical minimum and loss of contact; the steady arm of the
//    inner offset has a very low lateral force and stands at "about 62°";
//  * 4000 m, (+200, 0) mm: "greatly improved, returning to nominal operating levels", every
//    cantilever in the curve pull-off, the requisites of the thesis's ref. [43] (lateral force
//    ≥ 80 N, steady-arm angle ≤ 20°) fulfilled in the curve.
// And the lateral contact position recorded on the strip follows the stagger at every support.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <future>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"

using railcosim::test::run_cli;
using railcosim::test::slurp;
using railcosim::test::source;

namespace {

struct Arm {
    double s_m, stagger_m, lateral_N, angle_deg;
    bool pull_off;
};

// `railcosim check --supports` table: s, section, radius, stagger (mm), mast, lateral, vertical, angle, arm.
std::vector<Arm> steady_arms(const std::string& case_path) {
    const auto r = run_cli("check --supports " + case_path);
    EXPECT_EQ(r.status, 0) << r.err;
    std::vector<Arm> arms;
    std::istringstream in(r.out);
    std::string line;
    bool table = false;
    while (std::getline(in, line)) {
        if (line.rfind("s (m)", 0) == 0 && line.find("arm angle") != std::string::npos) { table = true; continue; }
        if (!table) continue;
        std::istringstream f(line);
        int section = 0;
        std::string radius, mast, kind;
        Arm a{};
        double vertical = 0.0;
        if (!(f >> a.s_m >> section >> radius >> a.stagger_m >> mast >> a.lateral_N >> vertical >> a.angle_deg >> kind)) continue;
        a.stagger_m *= 1e-3;
        a.pull_off = kind == "pull-off";
        arms.push_back(a);
    }
    return arms;
}

nlohmann::json run(const std::string& name, const std::string& dir) {
    const auto r = run_cli("run " + source("examples/curve-insertion/" + name + ".yaml") + " -q --no-report -o " + dir);
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(slurp(dir + "/summary.json"))["pantographs"][0];
}

}  // namespace

TEST(CurveInsertion, FourThousandMetreCurveDegradesAndTheStaggerChangeRestoresTheContact) {
    const std::string base = (std::filesystem::temp_directory_path() / "railcosim-curve-insertion").string();
    std::filesystem::remove_all(base);
    // Three runs of ~1 min each, two at a time.
    auto straight = std::async(std::launch::async, [&] { return run("straight", base + "/straight"); });
    auto r4000 = std::async(std::launch::async, [&] { return run("r4000", base + "/r4000"); });
    const nlohmann::json s = straight.get(), c = r4000.get();
    const nlohmann::json z = run("r4000-stagger-200-0", base + "/r4000-200-0");
    auto show = [](const char* what, const nlohmann::json& p) {
        std::printf("[ info ] %-28s Fm %7.2f  sigma %6.2f  Fm-3s %7.2f  max %7.2f  loss %6.3f %%  uplift %5.1f mm\n", what,
                    p["mean_N"].get<double>(), p["std_N"].get<double>(), p["stat_min_N"].get<double>(),
                    p["max_N"].get<double>(), p["loss_of_contact_percent"].get<double>(),
                    p["max_uplift_at_support_m"].get<double>() * 1e3);
    };
    show("straight, +-200 mm", s);
    show("R 4000 m, +-200 mm", c);
    show("R 4000 m, (+200, 0) mm", z);
    auto sigma_ok = [](const nlohmann::json& p) { return p["std_N"].get<double>() < 0.3 * p["mean_N"].get<double>(); };
    // Straight: nominal (EN 50367 σ < 0.3 Fm, Fmax < 350 N), mean at the target within 1 N.
    EXPECT_NEAR(s["mean_N"].get<double>(), 157.3, 1.0);
    EXPECT_TRUE(sigma_ok(s));
    EXPECT_LT(s["max_N"].get<double>(), 350.0);
    // 4000 m with ±200 mm: σ and max beyond the limits, negative statistical minimum, loss of contact.
    EXPECT_FALSE(sigma_ok(c));
    EXPECT_GT(c["max_N"].get<double>(), 350.0);
    EXPECT_LT(c["stat_min_N"].get<double>(), 0.0);
    EXPECT_GT(c["loss_of_contact_percent"].get<double>(), 0.0);
    // (+200, 0) mm: back within the limits, no loss of contact.
    EXPECT_TRUE(sigma_ok(z));
    EXPECT_LT(z["max_N"].get<double>(), 350.0);
    EXPECT_EQ(z["loss_of_contact_percent"].get<double>(), 0.0);

    // Steady arms: the inner offset at 715 m (window centre) of the ±200 mm curve is the stiff spot.
    const std::vector<Arm> arms_c = steady_arms(source("examples/curve-insertion/r4000.yaml"));
    const std::vector<Arm> arms_z = steady_arms(source("examples/curve-insertion/r4000-stagger-200-0.yaml"));
    ASSERT_FALSE(arms_c.empty());
    ASSERT_FALSE(arms_z.empty());
    for (const Arm& a : arms_c) {
        if (std::abs(a.s_m - 715.0) > 1e-6) continue;
        std::printf("[ info ] R 4000 m, +-200 mm: arm at 715 m: stagger %+.0f mm, lateral force %.1f N, angle %.1f deg\n",
                    a.stagger_m * 1e3, a.lateral_N, a.angle_deg);
        EXPECT_GT(a.stagger_m, 0.0) << "inner side (left) of the left curve";
        EXPECT_LT(std::abs(a.lateral_N), 80.0);
        EXPECT_GT(a.angle_deg, 45.0);
    }
    for (const Arm& a : arms_z) {
        if (a.s_m < 550.0 || a.s_m > 1155.0) continue;  // in the curve, away from its ends
        EXPECT_TRUE(a.pull_off) << a.s_m;
        EXPECT_GE(a.lateral_N, 80.0) << a.s_m;
        EXPECT_LE(a.angle_deg, 20.0) << a.s_m;
    }

    // The lateral contact position on the strip follows the stagger: at each support passed inside
    // the run, the contact is at the wire's design offset (the strip is centred on the track
    // centreline and tilts with the cant, so the offsets compare directly), up to the sideways swing
    // of the hinged steady arm as the pantograph lifts the wire: an arm at angle θ to the horizontal
    // moves the wire end by up to uplift·tan θ across the track (61° at the inner offsets: up to
    // 0.11 m for 60 mm of uplift; 35 mm was seen), plus 10 mm for the strip's own motion. A stagger
    // of the wrong side (0.4 m off) still fails.
    const double uplift = c["max_uplift_at_support_m"].get<double>();
    const auto e = run_cli("export " + base + "/r4000 --channels pantographs/benchmark/position,"
                           "pantographs/benchmark/lateral_on_strip,pantographs/benchmark/force_raw -o " + base + "/lat.csv");
    ASSERT_EQ(e.status, 0) << e.err;
    std::istringstream csv(slurp(base + "/lat.csv"));
    std::string line;
    std::getline(csv, line);  // header
    std::vector<double> pos, lat, force;
    while (std::getline(csv, line)) {
        double p = 0, l = 0, f = 0;
        char c1 = 0, c2 = 0;
        std::istringstream row(line);
        if (row >> p >> c1 >> l >> c2 >> f) { pos.push_back(p); lat.push_back(l); force.push_back(f); }
    }
    ASSERT_GT(pos.size(), 1000u);
    int checked = 0;
    for (const Arm& a : arms_c) {
        if (a.s_m < 500.0 || a.s_m > 870.0) continue;
        std::size_t best = 0;
        for (std::size_t i = 0; i < pos.size(); ++i)
            if (std::abs(pos[i] - a.s_m) < std::abs(pos[best] - a.s_m)) best = i;
        if (force[best] <= 0.0) continue;  // no contact at that instant: no contact position
        const double swing = uplift * std::tan(a.angle_deg * M_PI / 180.0);
        EXPECT_NEAR(lat[best], a.stagger_m, 0.01 + swing) << "support at " << a.s_m << " m, arm at " << a.angle_deg << " deg";
        ++checked;
    }
    EXPECT_GE(checked, 5);
    std::filesystem::remove_all(base);
}
