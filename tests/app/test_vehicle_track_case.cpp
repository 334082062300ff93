// Vehicle–track cases from the case file (issue 18; app/vehicle_case, io/vehicle_case;
// docs/vehicle-track.md, docs/user-guide.md §8): `railcosim check` prints the track model,
// `railcosim run` runs the co-simulation and writes the track channels and summary part, input
// errors name file, line and key; and mode (b), the co-simulation with the FE displacements
// ignored, agrees with mode (a), the standalone run, to round-off on the R 500 m curve of the
// thesis scenario (the path-coordinate driver: models/vehicle.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "app/vehicle_case.hpp"
#include "io/results_h5.hpp"
#include "models/vehicle_side_proxy.hpp"
#include "cli_runner.hpp"
#include "core/error.hpp"

using namespace railcosim;
using namespace railcosim::test;
namespace fs = std::filesystem;

namespace {

// examples/vehicle-track/<file> with its paths made absolute and the replacements applied, written
// to a temporary file.
std::string variant(const std::string& file, const std::string& tag, const std::vector<std::pair<std::string, std::string>>& repl) {
    std::string t = slurp(source("examples/vehicle-track/" + file));
    auto replace = [&](const std::string& from, const std::string& to) {
        const auto at = t.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        if (at != std::string::npos) t.replace(at, from.size(), to);
    };
    replace("{ file: ../vehicle/vehicle-b.yaml }", "{ file: " + source("examples/vehicle/vehicle-b.yaml") + " }");
    replace("../wheel-rail/profiles/", source("examples/wheel-rail/profiles/"));
    for (const auto& [a, b] : repl) replace(a, b);
    const fs::path dir = fs::temp_directory_path() / ("railcosim-vt-case-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const fs::path p = dir / (tag + ".yaml");
    std::ofstream(p) << t;
    return p.string();
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
    double m = 0.0;
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) m = std::max(m, std::abs(a[i] - b[i]));
    return m;
}

}  // namespace

TEST(VehicleTrackCase, CheckPrintsTheTrackModel) {
    const CliResult r = run_cli("check " + source("examples/vehicle-track/thesis-18-6-flexible.yaml"));
    ASSERT_EQ(r.status, 0) << r.err;
    std::printf("%s", r.out.c_str());
    EXPECT_NE(r.out.find("track model     flexible: flexible track s = 0.00 - 200.00 m"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("DOFs"), std::string::npos);
    EXPECT_NE(r.out.find("FE step 0.1 ms (Newmark), exchange interval 0.1 ms (1 FE steps)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("type line"), std::string::npos);
    EXPECT_NE(r.out.find("333 at 0.6006 m"), std::string::npos) << r.out;  // round(200 / 0.6) = 333 bays
    EXPECT_NE(r.out.find("track sections recorded at s = 120.00, 120.30 m"), std::string::npos) << r.out;
}

// Bad input: each error names the file, the line and the key.
TEST(VehicleTrackCase, InputErrorsNameFileLineAndKey) {
    struct Bad {
        std::string tag;
        std::vector<std::pair<std::string, std::string>> repl;
        std::string key, what;
        std::string cli = "check";
    };
    const std::vector<Bad> bad = {
        {"no-structure", {{"track_structure:", "unused_structure:"}}, "unused_structure", "unknown key"},
        {"section-off", {{"sections: [\"120.0 m\", \"120.3 m\"]", "sections: [\"120 m\", \"250 m\"]"}}, "track_output.sections",
         "off the flexible track"},
        {"exchange", {{"fe_step: \"0.1 ms\"", "fe_step: \"0.1 ms\"\n  exchange_interval: \"0.25 ms\""}},
         "simulation.exchange_interval", "whole multiple"},
        {"too-short", {{"length: \"200 m\", rail", "length: \"150 m\", rail"}}, "track_structure", "must stay"},
        {"mode", {{"track_model: flexible", "track_model: elastic"}}, "simulation.track_model", "rigid, rigid-cosim, flexible"},
        // The co-simulation's numerics (docs/user-guide.md §8.1).
        {"extrapolation", {{"fe_step: \"0.1 ms\"", "fe_step: \"0.1 ms\"\n  load_extrapolation: quadratic"}},
         ":41: simulation.load_extrapolation", "linear, held"},
        {"iteration-start", {{"fe_step: \"0.1 ms\"", "fe_step: \"0.1 ms\"\n  iteration_start: first"}},
         ":41: simulation.iteration_start", "last, extrapolated"},
        {"active-margin", {{"fe_step: \"0.1 ms\"", "fe_step: \"0.1 ms\"\n  active_section: { margin: \"0.5 m\" }"}},
         ":41: simulation.active_section.margin", "from 1 m to 1000 m"},
        {"active-move", {{"fe_step: \"0.1 ms\"", "fe_step: \"0.1 ms\"\n  active_section:\n    move_distance: \"-1 m\""}},
         ":42: simulation.active_section.move_distance", "from 0 m"},
        {"active-enabled", {{"fe_step: \"0.1 ms\"", "fe_step: \"0.1 ms\"\n  active_section: { enabled: maybe }"}},
         ":41: simulation.active_section.enabled", "true, false"},
        {"active-key", {{"fe_step: \"0.1 ms\"", "fe_step: \"0.1 ms\"\n  active_section: { length: \"20 m\" }"}},
         ":41: simulation.active_section.length", "unknown key"},
        {"active-unit", {{"fe_step: \"0.1 ms\"", "fe_step: \"0.1 ms\"\n  active_section: { margin: \"15 s\" }"}},
         ":41: simulation.active_section.margin", "length"},
    };
    for (const Bad& b : bad) {
        const std::string path = variant("thesis-18-6-flexible.yaml", b.tag, b.repl);
        const std::string out = (fs::temp_directory_path() / ("railcosim-vt-bad-" + std::to_string(::getpid()))).string();
        const CliResult r = run_cli(b.cli + " " + path + (b.cli == "run" ? " -q --no-report -o " + out : ""));
        EXPECT_NE(r.status, 0) << b.tag;
        EXPECT_NE(r.err.find(path), std::string::npos) << b.tag << ": " << r.err;
        EXPECT_NE(r.err.find(b.key), std::string::npos) << b.tag << ": " << r.err;
        EXPECT_NE(r.err.find(b.what), std::string::npos) << b.tag << ": " << r.err;
        std::printf("[ %s ] %s", b.tag.c_str(), r.err.c_str());
    }
    // --cosim processes for a vehicle on rigid track (nothing to co-simulate): refused, naming the option.
    const std::string path = variant("thesis-18-6-rigid.yaml", "cli-processes", {});
    const CliResult r = run_cli("run " + path + " -q --no-report --cosim processes -o " +
                                (fs::temp_directory_path() / ("railcosim-vt-p-" + std::to_string(::getpid()))).string());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("--cosim"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("in-process"), std::string::npos) << r.err;
    // The same from the case file: simulation.cosim named, with its line.
    const std::string path_key =
        variant("thesis-18-6-rigid.yaml", "key-processes", {{"track_model: rigid", "track_model: rigid\n  cosim: processes"}});
    const CliResult rk = run_cli("run " + path_key + " -q --no-report -o " +
                                 (fs::temp_directory_path() / ("railcosim-vt-p-" + std::to_string(::getpid()))).string());
    EXPECT_EQ(rk.status, 2) << rk.err;
    EXPECT_NE(rk.err.find(path_key + ":39: simulation.cosim"), std::string::npos) << rk.err;
    EXPECT_NE(rk.err.find("not co-simulated"), std::string::npos) << rk.err;
    // A co-simulation mode without a track_structure section.
    std::string t = slurp(variant("thesis-18-6-flexible.yaml", "nots", {}));
    t.erase(t.find("track_structure:"));
    const std::string p2 = (fs::temp_directory_path() / ("railcosim-vt-nots-" + std::to_string(::getpid()) + ".yaml")).string();
    std::ofstream(p2) << t;
    const CliResult r2 = run_cli("check " + p2);
    EXPECT_NE(r2.status, 0);
    EXPECT_NE(r2.err.find("simulation.track_model"), std::string::npos) << r2.err;
    EXPECT_NE(r2.err.find("needs a track_structure"), std::string::npos) << r2.err;
}

// The co-simulation's numerics from the case (docs/user-guide.md §8.1): the defaults are
// models::VehicleTrackOptions's, the keys reach the run options, `check` prints them.
TEST(VehicleTrackCase, NumericsKeysReachTheRunOptions) {
    const models::VehicleTrackOptions lib;
    const app::VehiclePrepared d = app::prepare_vehicle(variant("thesis-18-6-flexible.yaml", "numerics-default", {}));
    const models::VehicleTrackOptions od = app::vehicle_track_options(d);
    EXPECT_EQ(od.extrapolate_loads, lib.extrapolate_loads);
    EXPECT_EQ(od.extrapolated_start, lib.extrapolated_start);
    EXPECT_EQ(od.active_margin_m, lib.active_margin_m);
    EXPECT_EQ(od.active_hysteresis_m, lib.active_hysteresis_m);
    const std::string path = variant("thesis-18-6-flexible.yaml", "numerics",
                                     {{"fe_step: \"0.1 ms\"", "fe_step: \"0.1 ms\"\n  load_extrapolation: held\n  iteration_start: "
                                                                "last\n  active_section: { margin: \"8 m\", move_distance: \"4 m\" }"}});
    const models::VehicleTrackOptions o = app::vehicle_track_options(app::prepare_vehicle(path));
    EXPECT_FALSE(o.extrapolate_loads);
    EXPECT_FALSE(o.extrapolated_start);
    EXPECT_EQ(o.active_margin_m, 8.0);
    EXPECT_EQ(o.active_hysteresis_m, 4.0);
    const CliResult r = run_cli("check " + path);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("loads held over the exchange, iteration start last, active section 8 m beyond the wheels, moved "
                         "every 4 m"),
              std::string::npos)
        << r.out;
    const std::string off = variant("thesis-18-6-flexible.yaml", "numerics-off",
                                    {{"fe_step: \"0.1 ms\"", "fe_step: \"0.1 ms\"\n  active_section: { enabled: false }"}});
    EXPECT_EQ(app::vehicle_track_options(app::prepare_vehicle(off)).active_margin_m, 0.0);  // the whole track
    const CliResult r2 = run_cli("check " + off);
    ASSERT_EQ(r2.status, 0) << r2.err;
    EXPECT_NE(r2.out.find("loads linear over the exchange, iteration start extrapolated, active section off (the whole track)"),
              std::string::npos)
        << r2.out;
}

// Mode (a) against mode (b) on curved, canted track with the path-coordinate driver: vehicle B at
// 110 km/h from s = 75 m (the carbody 15 m into the entry transition of the thesis scenario, 60–180 m
// towards R 500 m and 180 mm cant) for 0.3 s, the flexible track over 55–105 m. Both runs start at
// the builder's design placement on the curve and carry the same curving transient.
// Not on the R 500 m arc itself [A]: a start at the design (centred) position on the arc at 110 km/h
// (or at its balance speed, 81 km/h) throws the leading wheelset onto its flange within 0.1 s,
// where S1002 on UIC60 1:20 meets the near-conformal contact the Hertz solution refuses (relative
// curvature B = −4e-4 1/m; the failure of the rigid example 3 at 417 m): the standalone run stops
// there too, so there is nothing to compare.
TEST(VehicleTrackCase, RigidCosimAgreesWithStandaloneOnACurve) {
    const std::string path = variant("thesis-18-6-rigid-cosim.yaml", "curve",
                                     {{"start_position: \"20 m\"", "start_position: \"75 m\""},
                                      {"length: \"150 m\"", "length: \"9.2 m\""},
                                      {"start: \"0 m\"", "start: \"55 m\""},
                                      {"length: \"200 m\", rail", "length: \"50 m\", rail"},
                                      {"window: { from: \"40 m\", to: \"155 m\" }", "window: { from: \"86 m\", to: \"89 m\" }"},
                                      {"sections: [\"120.0 m\", \"120.3 m\"]", "sections: [\"80 m\"]"}});
    const app::VehiclePrepared p = app::prepare_vehicle(path);
    const double T = 0.3;
    models::VehicleRunOptions ra = app::vehicle_run_options(p);
    ra.duration_s = T;
    ra.output_interval_s = 1e-3;
    ra.integrator.initial_step = 1e-5;
    const models::VehicleRunResult a = models::run_vehicle(*p.model, ra);
    ASSERT_TRUE(a.complete) << a.stop_reason;
    models::VehicleTrackOptions ob = app::vehicle_track_options(p);
    ob.duration_s = T;
    ob.record_every = 10;
    ob.integrator = ra.integrator;
    const models::VehicleTrackResult b = models::run_vehicle_track(*p.model, *p.rails, *p.track_fe, ob);
    ASSERT_TRUE(b.complete) << b.stop_reason;
    const models::VehicleRunResult& rb = b.records;  // t = 0 and every 1 ms, as a
    ASSERT_EQ(rb.t_s.size(), a.t_s.size());
    double dt = max_abs_diff(a.t_s, rb.t_s), dy = 0, dz = 0, dyaw = 0, dQ = 0, dY = 0, Qmax = 0, ymax = 0, yawmax = 0;
    for (std::size_t k = 0; k < a.wheelsets.size(); ++k) {
        const models::WheelsetRecord& wa = a.wheelsets[k];
        const models::WheelsetRecord& wb = rb.wheelsets[k];
        dy = std::max(dy, max_abs_diff(wa.y_m, wb.y_m));
        dz = std::max(dz, max_abs_diff(wa.z_m, wb.z_m));
        dyaw = std::max(dyaw, max_abs_diff(wa.yaw_rad, wb.yaw_rad));
        dQ = std::max({dQ, max_abs_diff(wa.left.Q_N, wb.left.Q_N), max_abs_diff(wa.right.Q_N, wb.right.Q_N)});
        dY = std::max({dY, max_abs_diff(wa.left.Y_N, wb.left.Y_N), max_abs_diff(wa.right.Y_N, wb.right.Y_N)});
        for (double q : wa.left.Q_N) Qmax = std::max(Qmax, std::abs(q));
        for (double y : wa.y_m) ymax = std::max(ymax, std::abs(y));
        for (double y : wa.yaw_rad) yawmax = std::max(yawmax, std::abs(y));
    }
    const double curvature = a.curvature_1_m.back();
    std::printf("[ curve a/b ] at the end R %.1f m, cant %.1f mrad under the carbody: %zu outputs, |t_a - t_b| <= %.2e s; largest difference y %.2e m "
                "(|y| <= %.2e m), z %.2e m, yaw %.2e rad (|yaw| <= %.2e), Q %.2e N (of %.0f N), Y %.2e N; CPU a %.2f s, b %.2f s\n",
                1.0 / curvature, 1e3 * a.cant_rad.back(), a.t_s.size(), dt, dy, ymax, dz, dyaw, yawmax, dQ, Qmax, dY, a.cpu_s,
                b.cpu_s);
    EXPECT_GT(curvature, 1.0 / 3000.0);  // in the transition: R = 500 m · 120 m / (s − 60 m) ≈ 2.5 km
    EXPECT_GT(std::abs(a.cant_rad.back()), 0.02);  // 21 mrad (negative: the left-hand curve's sign)
    EXPECT_LT(dt, 1e-12);
    EXPECT_LT(dy, 1e-12);
    EXPECT_LT(dz, 1e-12);
    EXPECT_LT(dyaw, 1e-12);
    // Found: y 6.5e-16 m, z 1.1e-16 m, yaw 2.2e-16 rad, Y 1.5e-5 N, Q 1.1e-3 N of 79 kN (1.3e-8): the
    // record times differ by 1.7e-14 s (the FE time is a sum of steps), which moves the start guess
    // of the wheelsets' arc projection (models/vehicle.cpp, wheelset_on_track: fixed-point steps,
    // exact in one step on straight track only); its residual on the curve, ~1e-12 m of penetration
    // through the Hertz stiffness, is the Q difference. On straight track (the models test) 5e-12.
    EXPECT_LT(dQ, 1e-7 * Qmax);
    EXPECT_LT(dY, 1e-7 * Qmax);
}

// A short flexible run through `railcosim run` (0.3 s at 110 km/h on the straight at the start):
// every output written, the track's channels in results.h5 and CSV, the track part of
// summary.json; the ballast carries the vehicle's weight (the sum of its static wheel loads) and
// the peak rail deflection under a wheel is the largest of the per-wheel channel.
TEST(VehicleTrackCase, FlexibleRunWritesTheTrackOutputs) {
    const std::string path = variant("thesis-18-6-flexible.yaml", "short",
                                     {{"length: \"150 m\"", "length: \"9.2 m\""},
                                      {"length: \"200 m\", rail", "length: \"50 m\", rail"},
                                      {"window: { from: \"40 m\", to: \"155 m\" }", "window: { from: \"23 m\", to: \"26 m\" }"},
                                      {"sections: [\"120.0 m\", \"120.3 m\"]", "sections: [\"25 m\", \"25.3 m\"]"}});
    const fs::path out = fs::temp_directory_path() / ("railcosim-vt-run-" + std::to_string(::getpid()));
    const CliResult r = run_cli("run " + path + " -q --no-report -o " + out.string());
    ASSERT_EQ(r.status, 0) << r.err << r.out;
    std::printf("%s", r.out.c_str());
    for (const char* f : {"summary.json", "results.h5", "track.csv", "track_section_0.csv", "track_section_1.csv",
                          "wheelset_ws1.csv", "vehicle.csv"})
        EXPECT_TRUE(fs::exists(out / f)) << f;
    const nlohmann::json s = nlohmann::json::parse(slurp((out / "summary.json").string()));
    ASSERT_TRUE(s.contains("track"));
    const nlohmann::json& t = s["track"];
    EXPECT_EQ(t["mode"], "flexible");
    EXPECT_GT(t["dofs"].get<long>(), 1000);
    EXPECT_EQ(t["unconverged_steps"].get<long>(), 0);
    double Q0 = 0.0;
    for (const auto& w : s["wheelsets"]) Q0 += w["Q0_N"][0].get<double>() + w["Q0_N"][1].get<double>();
    // The last row of track.csv: the ballast sum against the weight.
    std::ifstream tc(out / "track.csv");
    std::string head, line, last;
    std::getline(tc, head);
    while (std::getline(tc, line))
        if (!line.empty()) last = line;
    std::vector<double> row;
    for (std::size_t a = 0, b; a <= last.size(); a = b + 1) {
        b = last.find(',', a);
        if (b == std::string::npos) b = last.size();
        row.push_back(std::stod(last.substr(a, b - a)));
    }
    ASSERT_GE(row.size(), 3u);
    const double ballast = row[2];
    std::vector<std::string> cols;
    for (std::size_t a = 0, b; a <= head.size(); a = b + 1) {
        b = head.find(',', a);
        if (b == std::string::npos) b = head.size();
        cols.push_back(head.substr(a, b - a));
    }
    std::printf("[ flexible run ] %s columns in track.csv; weight (sum of Q0) %.1f kN, ballast sum at the end %.1f kN (%+.3f %%); "
                "max rail deflection %.4f mm (%s), max pad force %.2f kN, max ballast force %.2f kN; %ld steps, %d iterations at most\n",
                std::to_string(cols.size()).c_str(), 1e-3 * Q0, 1e-3 * ballast, 100 * (ballast / Q0 - 1),
                1e3 * t["max_rail_deflection_m"].get<double>(), t["max_rail_deflection_where"].get<std::string>().c_str(),
                1e-3 * t["max_pad_force_N"].get<double>(), 1e-3 * t["max_ballast_force_N"].get<double>(), t["steps"].get<long>(),
                t["max_iterations_used"].get<int>());
    EXPECT_NEAR(ballast / Q0, 1.0, 1e-3);  // found +0.024 % (the track's damping and inertia at the end)
    EXPECT_GT(t["max_rail_deflection_m"].get<double>(), 1e-4);
    EXPECT_LT(t["max_rail_deflection_m"].get<double>(), 5e-3);
    ASSERT_EQ(t["sections"].size(), 2u);
    EXPECT_NEAR(t["sections"][0]["s_m"].get<double>(), 25.0, 1e-12);
}

// The co-simulation's numerics as run in summary.json `track` (docs/user-guide.md §8.1): a short
// flexible run (1 m) with every numerics key away from its default, and a rigid-cosim one without
// the active section, each with the case's values and the loop's figures (iterations per exchange
// = iterations / exchanges; the exchanges = the duration over the exchange interval).
TEST(VehicleTrackCase, SummaryHasTheNumericsAsRun) {
    const std::string path = variant("thesis-18-6-flexible.yaml", "numerics",
                                     {{"length: \"150 m\"", "length: \"1 m\""},
                                      {"length: \"200 m\", rail", "length: \"50 m\", rail"},
                                      {"window: { from: \"40 m\", to: \"155 m\" }", "window: { from: \"20 m\", to: \"23 m\" }"},
                                      {"sections: [\"120.0 m\", \"120.3 m\"]", "sections: [\"25 m\"]"}});
    struct Run {
        const char* mode;
        std::string sets;
        const char *extrapolation, *start;
        bool active;
        double margin_m, move_m, exchange_s;
    };
    const Run runs[] = {
        {"flexible",
         " --set simulation.load_extrapolation=held --set simulation.iteration_start=last --set \"simulation.exchange_interval=0.2 ms\""
         " --set \"simulation.active_section={ margin: 5 m, move_distance: 2 m }\"",
         "held", "last", true, 5.0, 2.0, 2e-4},
        {"rigid-cosim", " --set simulation.track_model=rigid-cosim --set \"simulation.active_section={ enabled: false }\"", "linear",
         "extrapolated", false, 15.0, 10.0, 1e-4},
    };
    for (const Run& x : runs) {
        const fs::path out = fs::temp_directory_path() / ("railcosim-vt-numerics-" + std::string(x.mode) + "-" + std::to_string(::getpid()));
        const CliResult r = run_cli("run " + path + " -q --no-report -o " + out.string() + x.sets);
        ASSERT_EQ(r.status, 0) << r.err << r.out;
        const nlohmann::json t = nlohmann::json::parse(slurp((out / "summary.json").string()))["track"];
        std::printf("[ numerics in summary ] %s: %s\n", x.mode, t.dump().substr(0, 420).c_str());
        EXPECT_EQ(t["mode"], x.mode);
        EXPECT_EQ(t["cosim"], "in-process");
        EXPECT_EQ(t["load_extrapolation"], x.extrapolation);
        EXPECT_EQ(t["iteration_start"], x.start);
        EXPECT_DOUBLE_EQ(t["fe_step_s"].get<double>(), 1e-4);
        EXPECT_DOUBLE_EQ(t["exchange_interval_s"].get<double>(), x.exchange_s);
        const nlohmann::json& a = t["active_section"];
        EXPECT_EQ(a["enabled"].get<bool>(), x.active);
        EXPECT_DOUBLE_EQ(a["margin_m"].get<double>(), x.margin_m);
        EXPECT_DOUBLE_EQ(a["move_distance_m"].get<double>(), x.move_m);
        if (x.active) {
            EXPECT_LT(a["last_dofs"].get<long>(), t["dofs"].get<long>());  // 5 m beyond the outer wheels, of the 50 m track
        } else {
            EXPECT_EQ(a["last_dofs"].get<long>(), t["dofs"].get<long>());
            EXPECT_EQ(a["sections_built"].get<long>(), 1);
        }
        const long exchanges = t["steps"].get<long>(), iterations = t["iterations"].get<long>();
        const double duration_s = 1.0 / (110.0 / 3.6);
        EXPECT_EQ(exchanges, std::lround(duration_s / x.exchange_s));
        EXPECT_GE(iterations, exchanges);  // at least one iteration each
        EXPECT_DOUBLE_EQ(t["iterations_per_exchange"].get<double>(), static_cast<double>(iterations) / static_cast<double>(exchanges));
        EXPECT_EQ(t["unconverged_steps"].get<long>(), 0);
        fs::remove_all(out);
    }
}

// A vehicle–track run streams its records to results.h5 (app/vehicle_results.cpp VehicleStream,
// models::VehicleTrackOptions::on_block; issue 18: memory flat in the run's length): the streamed
// run's results.h5 channels (every one, bit for bit), CSV files (byte for byte) and summary.json
// (without the CPU times) equal those of the same run held in memory (--animation is not streamed).
// 5 m at 0.1 ms output: 1 637 outputs, one full block of 1 024 and the rest.
TEST(VehicleTrackCase, StreamedRunEqualsTheRunHeldInMemory) {
    const std::string path = variant("thesis-18-6-flexible.yaml", "stream",
                                     {{"length: \"150 m\"", "length: \"5 m\""},
                                      {"length: \"200 m\", rail", "length: \"50 m\", rail"},
                                      {"output_interval: \"2 ms\"", "output_interval: \"0.1 ms\""},
                                      {"window: { from: \"40 m\", to: \"155 m\" }", "window: { from: \"21 m\", to: \"24 m\" }"},
                                      {"sections: [\"120.0 m\", \"120.3 m\"]", "sections: [\"25 m\", \"25.3 m\"]"}});
    const std::string tag = std::to_string(::getpid());
    const fs::path a = fs::temp_directory_path() / ("railcosim-vt-streamed-" + tag),
                   b = fs::temp_directory_path() / ("railcosim-vt-in-memory-" + tag);
    const CliResult ra = run_cli("run " + path + " -q --no-report -o " + a.string());
    ASSERT_EQ(ra.status, 0) << ra.err << ra.out;
    const CliResult rb = run_cli("run " + path + " -q --no-report --animation -o " + b.string());
    ASSERT_EQ(rb.status, 0) << rb.err << rb.out;
    const std::vector<std::string> names = io::list_channels((a / "results.h5").string());
    ASSERT_EQ(names, io::list_channels((b / "results.h5").string()));
    std::size_t differing = 0, samples = 0, track_channels = 0;
    for (const std::string& n : names) {
        io::Channel ca, cb;
        ASSERT_TRUE(io::read_channel((a / "results.h5").string(), n, ca)) << n;
        ASSERT_TRUE(io::read_channel((b / "results.h5").string(), n, cb)) << n;
        samples += ca.data.size();
        if (n.rfind("track/", 0) == 0) ++track_channels;
        if (ca.unit != cb.unit || ca.data.size() != cb.data.size() ||
            (!ca.data.empty() && std::memcmp(ca.data.data(), cb.data.data(), ca.data.size() * sizeof(double)) != 0))
            ++differing;
    }
    io::Channel time;
    ASSERT_TRUE(io::read_channel((a / "results.h5").string(), "vehicle/time", time));
    std::size_t csvs = 0;
    for (const auto& e : fs::directory_iterator(b))
        if (e.path().extension() == ".csv") {
            ++csvs;
            EXPECT_EQ(slurp((a / e.path().filename()).string()), slurp(e.path().string())) << e.path().filename();
        }
    auto summary = [](const fs::path& d) {
        nlohmann::json j = nlohmann::json::parse(slurp((d / "summary.json").string()));
        j["performance"].erase("cpu_s");
        j["performance"].erase("cpu_per_simulated_s");
        return j;
    };
    std::printf("[ streamed vehicle-track run ] %zu outputs, %zu channels (%zu track) with %zu samples, %zu differ; %zu CSV files\n",
                time.data.size(), names.size(), track_channels, samples, differing, csvs);
    EXPECT_EQ(time.data.size(), 1637u);  // more than one block (1 024)
    EXPECT_GT(track_channels, 30u);
    EXPECT_EQ(differing, 0u);
    EXPECT_GE(csvs, 8u);  // vehicle, 4 wheelsets, track, 2 sections
    EXPECT_EQ(summary(a), summary(b));
    fs::remove_all(a);
    fs::remove_all(b);
}

// Example 2 of issue 18 end to end (long: about 4 min CPU): the thesis scenario in the three modes
// through `railcosim run` (examples/vehicle-track/thesis-18-6-*.yaml, 150 m at 110 km/h, the
// straight and the entry transition). Modes (a) and (b) agree to round-off along the whole run;
// mode (c) is printed against (a) (the differences the flexible track makes) and its track part
// checked: no unconverged exchange, the ballast carrying the vehicle.
TEST(VehicleTrackLong, ThesisScenarioThreeModes) {
    const fs::path base = fs::temp_directory_path() / ("railcosim-vt-modes-" + std::to_string(::getpid()));
    std::vector<std::vector<std::vector<double>>> cols;  // per mode: s, lateral, yaw, vertical, Q_left, Q_right
    for (const char* m : {"rigid", "rigid-cosim", "flexible"}) {
        const fs::path out = base / m;
        // The velocity tolerance of the former default, 1e-7 m/s: the (a)/(b) bounds below are the
        // round-off found there. At the default 1e-6 m/s (docs/vehicle.md "Step count") (a) and (b)
        // agree to lateral 2.5e-14 m, yaw 1.8e-14 rad, vertical 1.8e-14 m, Q 2.8e-3 N of 82 kN
        // (3.4e-8): the step control amplifies the round-off more at the looser setting.
        const CliResult r = run_cli("run -q --no-report " + variant(std::string("thesis-18-6-") + m + ".yaml", m, {}) +
                                    " --set 'simulation.atol_velocity=1e-7 m/s' -o " + out.string());
        ASSERT_EQ(r.status, 0) << m << ": " << r.err;
        const std::string t = slurp((out / "wheelset_ws1.csv").string());
        std::vector<std::string> head;
        std::vector<std::vector<double>> c(6);
        std::size_t pos = 0, eol = t.find('\n');
        {
            const std::string h = t.substr(0, eol);
            for (std::size_t a = 0, b; a <= h.size(); a = b + 1) {
                b = h.find(',', a);
                if (b == std::string::npos) b = h.size();
                head.push_back(h.substr(a, b - a));
            }
        }
        const std::vector<std::string> want = {"s_m", "lateral_m", "angle_of_attack_rad", "vertical_m", "Q_left_N", "Q_right_N"};
        std::vector<std::size_t> idx;
        for (const std::string& w : want) idx.push_back(static_cast<std::size_t>(std::find(head.begin(), head.end(), w) - head.begin()));
        for (pos = eol + 1; pos < t.size(); pos = eol + 1) {
            eol = t.find('\n', pos);
            if (eol == std::string::npos) eol = t.size();
            std::vector<double> row;
            const std::string l = t.substr(pos, eol - pos);
            for (std::size_t a = 0, b; a <= l.size() && !l.empty(); a = b + 1) {
                b = l.find(',', a);
                if (b == std::string::npos) b = l.size();
                row.push_back(std::stod(l.substr(a, b - a)));
            }
            if (row.empty()) continue;
            for (std::size_t k = 0; k < 6; ++k) c[k].push_back(row[idx[k]]);
        }
        cols.push_back(c);
        std::printf("[ three modes ] %s: %s", m, r.out.substr(r.out.rfind("  ", r.out.find("CPU for")) ).c_str());
    }
    const char* names[] = {"s", "lateral", "angle of attack", "vertical", "Q left", "Q right"};
    for (std::size_t k = 1; k < 6; ++k) {
        const double ab = max_abs_diff(cols[0][k], cols[1][k]), ac = max_abs_diff(cols[0][k], cols[2][k]);
        double range = 0;
        for (double v : cols[0][k]) range = std::max(range, std::abs(v));
        std::printf("[ three modes ] ws1 %-16s |a| <= %.4g; |b - a| <= %.3g; |c - a| <= %.4g\n", names[k], range, ab, ac);
        // Found over the 150 m: lateral 1.9e-14 m, yaw 3.3e-14 rad, vertical 5.0e-14 m, Q 1.5e-4 N of
        // 93–116 kN (1.6e-9; the curve's arc-projection residual, as in ...OnACurve, through the
        // transition's ringing bursts).
        if (k == 1 || k == 2 || k == 3) EXPECT_LT(ab, 1e-12) << names[k];
        if (k >= 4) EXPECT_LT(ab, 1e-8 * range) << names[k];
    }
    EXPECT_EQ(cols[0][0].size(), cols[2][0].size());
    const nlohmann::json s = nlohmann::json::parse(slurp((base / "flexible" / "summary.json").string()));
    // 0 unconverged exchanges before the merge of the contact-birth change (cjump); 1 after it: at
    // t = 2.1029 s wheelset 3's right wheel in two-point contact (Q 93 -> 116 kN within the
    // exchange), Aitken's factor going negative and the residual still 126-227 N at iteration 20
    // (docs/vehicle-track.md). With the factor clipped to [0.05, 1] in every iteration: 0, at most
    // 12 iterations.
    std::printf("[ three modes ] flexible: %ld unconverged of %ld exchanges\n", s["track"]["unconverged_steps"].get<long>(),
                s["track"]["steps"].get<long>());
    EXPECT_EQ(s["track"]["unconverged_steps"].get<long>(), 0);
    std::printf("[ three modes ] flexible: max rail deflection %.4f mm (%s), max pad force %.2f kN, max ballast force %.2f kN\n",
                1e3 * s["track"]["max_rail_deflection_m"].get<double>(), s["track"]["max_rail_deflection_where"].get<std::string>().c_str(),
                1e-3 * s["track"]["max_pad_force_N"].get<double>(), 1e-3 * s["track"]["max_ballast_force_N"].get<double>());
    // The three runs' outputs (~45 MB) are kept only when the test failed, for inspection
    // (tools/compare_track_modes.py draws them): a passing suite leaves nothing in the temp directory.
    if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

// ---- `--cosim processes`: the vehicle in a second process (models/vehicle_side_proxy.hpp) ----------

namespace {

// The short runs of the two-process tests: 9.2 m of the thesis scenario on a 50 m track (as
// FlexibleRunWritesTheTrackOutputs), in the given mode file.
std::string short_variant(const std::string& file, const std::string& tag) {
    return variant(file, tag,
                   {{"length: \"150 m\"", "length: \"9.2 m\""},
                    {"length: \"200 m\", rail", "length: \"50 m\", rail"},
                    {"window: { from: \"40 m\", to: \"155 m\" }", "window: { from: \"23 m\", to: \"26 m\" }"},
                    {"sections: [\"120.0 m\", \"120.3 m\"]", "sections: [\"25 m\", \"25.3 m\"]"}});
}

// Every channel of results.h5 (the 1-D datasets and each column of the 2-D ones), by name.
std::vector<io::Channel> all_channels(const std::string& path) {
    std::vector<io::Channel> out;
    for (const std::string& n : io::list_channels(path)) {
        io::Channel c;
        EXPECT_TRUE(io::read_channel(path, n, c)) << n;
        out.push_back(std::move(c));
    }
    for (const std::string& d : io::list_column_datasets(path))
        for (int k = 0;; ++k) {
            io::Channel c;
            if (!io::read_channel(path, d + "/" + std::to_string(k), c)) break;
            out.push_back(std::move(c));
        }
    return out;
}

// The summary without what differs by design between two runs: wall-clock and CPU figures, the
// command line, and the transport itself.
nlohmann::json physics(const fs::path& summary) {
    nlohmann::json j = nlohmann::json::parse(slurp(summary.string()));
    for (const char* k : {"performance", "date_utc", "command"})
        j.erase(k);
    if (j.contains("track")) j["track"].erase("cosim");
    return j;
}

}  // namespace

// The same run with the vehicle in this process and in a second one gives the same bits: every
// results.h5 channel compared bit for bit, every CSV byte for byte, summary.json apart from the
// timings and the transport; in both co-simulation modes (RigidCosim: the vehicle evaluates the
// rigid-rail contact itself; Flexible: the track side does, and hands the loads over).
TEST(VehicleTrackProcesses, InProcessAndTwoProcessRunsAreBitIdentical) {
    const fs::path root = fs::temp_directory_path() / ("railcosim-vt-proc-" + std::to_string(::getpid()));
    for (const char* mode : {"rigid-cosim", "flexible"}) {
        const std::string path = short_variant(std::string("thesis-18-6-") + mode + ".yaml", std::string("proc-") + mode);
        std::map<std::string, std::string> err;
        for (const char* transport : {"in-process", "processes"}) {
            const fs::path out = root / mode / transport;
            const CliResult r = run_cli("run " + path + " -q --no-report --cosim " + transport + " -o " + out.string());
            ASSERT_EQ(r.status, 0) << mode << " " << transport << ": " << r.err << r.out;
            err[transport] = r.err;
        }
        EXPECT_EQ(err["in-process"], err["processes"]) << mode;  // the same warnings
        const fs::path a = root / mode / "in-process", b = root / mode / "processes";
        const std::vector<io::Channel> ca = all_channels((a / "results.h5").string()), cb = all_channels((b / "results.h5").string());
        ASSERT_EQ(ca.size(), cb.size()) << mode;
        ASSERT_GT(ca.size(), 50u) << mode;
        std::size_t values = 0, differing = 0;
        for (std::size_t i = 0; i < ca.size(); ++i) {
            ASSERT_EQ(ca[i].name, cb[i].name);
            ASSERT_EQ(ca[i].data.size(), cb[i].data.size()) << ca[i].name;
            const bool same = ca[i].data.empty() ||
                              std::memcmp(ca[i].data.data(), cb[i].data.data(), ca[i].data.size() * sizeof(double)) == 0;
            if (!same) ++differing;
            EXPECT_TRUE(same) << mode << ": channel " << ca[i].name << " differs";
            values += ca[i].data.size();
        }
        std::size_t csvs = 0;
        for (const auto& e : fs::directory_iterator(a))
            if (e.path().extension() == ".csv") {
                ++csvs;
                EXPECT_EQ(slurp(e.path().string()), slurp((b / e.path().filename()).string())) << mode << " " << e.path().filename();
            }
        EXPECT_GE(csvs, 4u);
        const nlohmann::json sa = physics(a / "summary.json"), sb = physics(b / "summary.json");
        EXPECT_EQ(sa, sb) << mode;
        EXPECT_EQ(nlohmann::json::parse(slurp((b / "summary.json").string()))["track"]["cosim"], "processes");
        std::printf("[ %s ] in-process vs processes: %zu channels (%zu values) of results.h5, %zu differ; %zu CSV files; "
                    "%ld steps\n",
                    mode, ca.size(), values, differing, csvs, sa["track"]["steps"].get<long>());
    }
    fs::remove_all(root);
}

// The vehicle process dies in the middle of a run: the track side stops within 5 s with a clear
// error (exit 3, the numerical-failure status, naming the vehicle process and the signal), keeps
// its results marked incomplete, and leaves no shared-memory segment.
TEST(VehicleTrackProcesses, KilledVehicleProcessStopsTheRunWithinFiveSeconds) {
    const fs::path dir = fs::temp_directory_path() / ("railcosim-vt-kill-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    // 30 m of run on the 200 m track (the other tests' 9.2 m on 50 m finish in about 2 s of CPU at
    // the default tolerances: the run must still be going when the vehicle process is killed).
    const std::string path = variant("thesis-18-6-flexible.yaml", "kill",
                                     {{"length: \"150 m\"", "length: \"30 m\""},
                                      {"window: { from: \"40 m\", to: \"155 m\" }", "window: { from: \"23 m\", to: \"26 m\" }"},
                                      {"sections: [\"120.0 m\", \"120.3 m\"]", "sections: [\"25 m\", \"25.3 m\"]"}});
    {
        std::ofstream f(dir / "kill.sh");
        f << "#!/bin/sh\n"
          << RAILCOSIM_BINARY << " run " << path << " -q --no-report --cosim processes -o " << (dir / "out").string()
          << " 2> " << (dir / "err").string() << " &\n"
          << "fe=$!\necho $fe > " << (dir / "fe.pid").string() << "\n"
          << "for i in $(seq 1 200); do v=$(pgrep -P $fe -f vehicle-peer); [ -n \"$v\" ] && break; sleep 0.05; done\n"
          << "sleep 2\n"  // into the time loop (the track is built and its static state solved first)
          << "kill -9 $v\nt0=$(date +%s%N)\nwait $fe\nst=$?\nt1=$(date +%s%N)\n"
          << "echo $st $(( (t1 - t0) / 1000000 )) > " << (dir / "outcome").string() << "\n";
    }
    const int raw = std::system(("sh " + (dir / "kill.sh").string()).c_str());
    ASSERT_TRUE(WIFEXITED(raw));
    std::istringstream in(slurp((dir / "outcome").string()));
    int status = -1;
    long ms = 0;
    in >> status >> ms;
    const std::string err = slurp((dir / "err").string());
    std::printf("[ killed vehicle process ] exit %d, %.3f s after the kill: %s", status, 1e-3 * static_cast<double>(ms), err.c_str());
    EXPECT_EQ(status, 3) << err;
    EXPECT_LT(ms, 5000);
    EXPECT_NE(err.find("vehicle process"), std::string::npos) << err;
    EXPECT_NE(err.find("SIGKILL"), std::string::npos) << err;
    const auto j = nlohmann::json::parse(slurp((dir / "out" / "summary.json").string()));
    EXPECT_FALSE(j["complete"].get<bool>());
    EXPECT_NE(j["stop_reason"].get<std::string>().find("the vehicle process failed"), std::string::npos) << j["stop_reason"];
    EXPECT_TRUE(fs::exists(dir / "out" / "results.h5"));
    const std::string prefix = "railcosim-" + slurp((dir / "fe.pid").string()).substr(0, slurp((dir / "fe.pid").string()).find('\n')) + "-";
    for (const auto& e : fs::directory_iterator("/dev/shm")) EXPECT_NE(e.path().filename().string().rfind(prefix, 0), 0u) << e.path();
    fs::remove_all(dir);
}

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

}  // namespace

// The proxy and the vehicle process's loop (models/vehicle_side_proxy.hpp) over a real channel,
// the vehicle served by a thread with a model of its own (the same case loaded again), with what
// the case file cannot switch on yet: the loads extrapolated linearly over the exchange (the load
// predictor travels in the start record) and the extrapolated start of the exchange iteration.
// The records, the track's final displacement and the vehicle integrator's counts are the
// in-process run's, bit for bit.
TEST(VehicleTrackProcesses, ProxyCarriesTheLoadPredictorBitForBit) {
    const std::string path = short_variant("thesis-18-6-flexible.yaml", "proxy-linear");
    const app::VehiclePrepared prep = app::prepare_vehicle(path), served = app::prepare_vehicle(path);
    models::VehicleTrackOptions o = app::vehicle_track_options(prep);
    o.duration_s = 0.05;  // 500 exchanges
    o.extrapolate_loads = true;
    o.extrapolated_start = true;
    const models::VehicleTrackResult a = models::run_vehicle_track(*prep.model, *prep.rails, *prep.track_fe, o);
    ASSERT_TRUE(a.complete) << a.stop_reason;

    const models::VehicleModel& m = *prep.model;
    const auto nw = static_cast<std::uint32_t>(m.wheelsets.size());
    cosim::ShmChannel ch = cosim::ShmChannel::create(nw, models::vehicle_request_bytes(m), models::vehicle_reply_bytes(m));
    std::string served_error;
    std::thread vehicle([&, name = ch.name()] {
        try {
            const models::VehicleModel& vm = *served.model;
            cosim::ShmChannel peer =
                cosim::ShmChannel::open(name, nw, models::vehicle_request_bytes(vm), models::vehicle_reply_bytes(vm));
            models::serve_vehicle(peer, vm);
        } catch (const std::exception& e) {
            served_error = e.what();
        }
    });
    models::VehicleSide::LoadPredictor seen = models::VehicleSide::LoadPredictor::Hold;
    o.make_vehicle_side = [&](const models::VehicleModel& model, const mbs::MbState& initial,
                              models::VehicleSide::Interface interface, models::VehicleSide::LoadPredictor predictor,
                              const mbs::MbIntegratorOptions& io, const std::vector<models::WheelsetLoad>& start_loads) {
        seen = predictor;
        return std::make_unique<models::VehicleSideProxy>(ch, model, initial, interface, predictor, io, start_loads);
    };
    const models::VehicleTrackResult b = models::run_vehicle_track(*prep.model, *prep.rails, *prep.track_fe, o);
    vehicle.join();
    EXPECT_EQ(served_error, "");
    ASSERT_TRUE(b.complete) << b.stop_reason;
    EXPECT_EQ(seen, models::VehicleSide::LoadPredictor::Linear);
    EXPECT_TRUE(same_bits(a.t_s, b.t_s));
    ASSERT_EQ(a.wheelsets.size(), b.wheelsets.size());
    for (std::size_t k = 0; k < a.wheelsets.size(); ++k) {
        const models::VehicleTrackWheelsetRecord &x = a.wheelsets[k], &y = b.wheelsets[k];
        for (auto f : {&models::VehicleTrackWheelsetRecord::s_m, &models::VehicleTrackWheelsetRecord::y_m,
                       &models::VehicleTrackWheelsetRecord::z_m, &models::VehicleTrackWheelsetRecord::yaw_rad})
            EXPECT_TRUE(same_bits(x.*f, y.*f)) << x.name;
        for (auto w : {&models::VehicleTrackWheelsetRecord::left, &models::VehicleTrackWheelsetRecord::right})
            for (auto f : {&models::VehicleTrackWheelRecord::Q_N, &models::VehicleTrackWheelRecord::Y_N,
                           &models::VehicleTrackWheelRecord::rail_deflection_m})
                EXPECT_TRUE(same_bits((x.*w).*f, (y.*w).*f)) << x.name;
    }
    EXPECT_TRUE(same_bits(a.pad_force_N, b.pad_force_N));
    EXPECT_TRUE(same_bits(a.ballast_force_N, b.ballast_force_N));
    ASSERT_EQ(a.track_d_end.size(), b.track_d_end.size());
    EXPECT_EQ(std::memcmp(a.track_d_end.data(), b.track_d_end.data(), sizeof(double) * static_cast<std::size_t>(a.track_d_end.size())), 0);
    EXPECT_EQ(a.vehicle.steps, b.vehicle.steps);
    EXPECT_EQ(a.vehicle.rhs_evals, b.vehicle.rhs_evals);
    EXPECT_EQ(a.loop.steps, b.loop.steps);
    EXPECT_EQ(a.loop.unconverged_steps, b.loop.unconverged_steps);
    std::printf("[ proxy, linear load predictor ] %ld exchanges, %zu records, CVODE %ld steps / %ld right-hand sides in both; "
                "Q of ws1 left at the end %.3f N\n",
                b.loop.steps, b.t_s.size(), b.vehicle.steps, b.vehicle.rhs_evals, b.wheelsets[0].left.Q_N.back());
    // Not the held-load run: the predictor acted (the Q records differ from a Hold run's).
    o.make_vehicle_side = nullptr;
    o.extrapolate_loads = false;
    const models::VehicleTrackResult hold = models::run_vehicle_track(*prep.model, *prep.rails, *prep.track_fe, o);
    EXPECT_FALSE(same_bits(hold.wheelsets[0].left.Q_N, b.wheelsets[0].left.Q_N));
}
