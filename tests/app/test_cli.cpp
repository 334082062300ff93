// End-to-end tests of the command line: check, run, exit codes, determinism.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>

#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <utility>
#include <vector>

#include "cli_runner.hpp"

using railcosim::test::run_cli;
using railcosim::test::slurp;
using railcosim::test::source;

namespace {
std::string temp_dir(const std::string& name) {
    const auto d = std::filesystem::temp_directory_path() / ("railcosim-test-" + std::to_string(::getpid()) + "-" + name);
    std::filesystem::remove_all(d);
    return d.string();
}
// The case at `source_path` with each `from` replaced once by its `to`, written to dir/case.yaml
// (dir created); returns that path.
std::string edited_case(const std::string& dir, const std::string& source_path,
                        const std::vector<std::pair<std::string, std::string>>& edits) {
    std::filesystem::create_directories(dir);
    std::string text = slurp(source_path);
    for (const auto& [from, to] : edits) {
        const auto at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        if (at != std::string::npos) text.replace(at, from.size(), to);
    }
    const std::string path = dir + "/case.yaml";
    std::ofstream(path) << text;
    return path;
}
}  // namespace

TEST(Cli, VersionAndHelp) {
    const auto v = run_cli("--version");
    EXPECT_EQ(v.status, 0);
    // The version and the git commit of the build, "dirty" where tracked files differed (issue 22).
    EXPECT_TRUE(std::regex_match(v.out, std::regex("railcosim [0-9]+\\.[0-9]+\\.[0-9]+ \\(git ([0-9a-f]{40}|unknown)(, dirty)?\\)\n")))
        << v.out;
    for (const char* sub : {"check", "run", "validate", "report", "export", "wheelrail"}) {
        const auto h = run_cli(std::string(sub) + " --help");
        EXPECT_EQ(h.status, 0) << sub;
        EXPECT_NE(h.out.find("Example"), std::string::npos) << sub;
    }
}

TEST(Cli, CheckPrintsModelSummary) {
    const auto r = run_cli("check " + source("examples/en50318/300kmh.yaml"));
    ASSERT_EQ(r.status, 0) << r.err;
    for (const char* key : {"spans           10", "droppers        90", "nodes", "elements", "DOFs", "wave speed",
                            "EN 50119 check", "0.7 C: pass", "initialisation"})
        EXPECT_NE(r.out.find(key), std::string::npos) << key << "\n" << r.out;
    // Mesh resolution: the 6.5 m dropper bays in 24 elements of 0.271 m; the wave ahead of the
    // pantograph at 20 Hz is (121.72 − 83.33 m/s) / 20 Hz = 1.92 m, 7.1 elements.
    EXPECT_NE(r.out.find("contact-wire elements up to 0.271 m"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("(C - v)/f = 1.92 m, spans 7.1 of them (>= 7)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("time step       0.125 ms (the default, docs/convergence.md)"), std::string::npos) << r.out;
}

// A case that sets its own step says so, with the default beside it.
TEST(Cli, CheckPrintsATimeStepSetInTheCase) {
    const auto r = run_cli("check " + source("examples/benchmark/benchmark-300kmh.yaml"));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("time step       0.25 ms (set in the case; the default is 0.125 ms)"), std::string::npos)
        << r.out;
}

// A mesh too coarse for the waves running ahead of the pantograph is flagged (not an error: the
// engineer may want a quick coarse run): 12 elements at 300 km/h give 3.5 per wavelength.
TEST(Cli, CheckFlagsAMeshTooCoarseForTheSpeed) {
    const std::string dir = temp_dir("coarse");
    std::string text = slurp(source("examples/en50318/300kmh.yaml"));
    const std::string mesh = "mesh: { elements_between_droppers: 24 }";
    ASSERT_NE(text.find(mesh), std::string::npos);
    text.replace(text.find(mesh), mesh.size(), "mesh: { elements_between_droppers: 12 }");
    std::filesystem::create_directories(dir);
    { std::ofstream(dir + "/coarse.yaml") << text; }
    const auto r = run_cli("check " + dir + "/coarse.yaml");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("spans 3.5 of them (< 7 !"), std::string::npos) << r.out;
}

// A balance-weight end is named in the summary with the inertia of its tensioners, n T/g (weights
// T/n moving n times as fast): 3 · 20 kN / 9.80665 = 6.12 t and 16 kN → 4.89 t. Both ends on
// weights with the messenger free along the track is refused with exit code 2 and the key, unless
// the section has a midpoint anchor.
TEST(Cli, CheckPrintsBalanceWeightEnds) {
    const std::string dir = temp_dir("weights");
    std::string text = slurp(source("examples/en50318/300kmh.yaml"));
    const std::string ends = "    termination: absorbing\n";
    ASSERT_NE(text.find(ends), std::string::npos);
    std::filesystem::create_directories(dir);
    {
        std::string t = text;
        t.insert(t.find(ends) + ends.size(), "    tensioning: { end: balance_weight }\n");
        std::ofstream(dir + "/end.yaml") << t;
        t = text;
        t.insert(t.find(ends) + ends.size(), "    tensioning: { start: balance_weight, end: balance_weight }\n");
        std::ofstream(dir + "/both.yaml") << t;
        t = text;
        t.insert(t.find(ends) + ends.size(),
                 "    tensioning: { start: balance_weight, end: balance_weight, midpoint_anchor: true }\n");
        std::ofstream(dir + "/anchored.yaml") << t;
    }
    const auto r = run_cli("check " + dir + "/end.yaml");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("ends            absorbing; balance weights at the end (1:3, inertia 6.12 / 4.89 t along "
                         "the track at the contact wire / messenger end)"),
              std::string::npos)
        << r.out;
    const auto both = run_cli("check " + dir + "/both.yaml");
    EXPECT_EQ(both.status, 2);
    EXPECT_NE(both.err.find("catenary.ends.tensioning: balance weights at both ends of section 1"), std::string::npos)
        << both.err;
    const auto anchored = run_cli("check " + dir + "/anchored.yaml");  // with its fixed point: accepted
    ASSERT_EQ(anchored.status, 0) << anchored.err;
    EXPECT_NE(anchored.out.find("balance weights at the start and the end (1:3, inertia 6.12 / 4.89 t along the track at "
                                "the contact wire / messenger end); midpoint anchor at 300.0 m"),
              std::string::npos)
        << anchored.out;
}

TEST(Cli, BadCaseGivesOneLineErrorAndExitTwo) {
    const auto r = run_cli("check " + source("tests/io/malformed/zero_tension.yaml"));
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("zero_tension.yaml:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("tension"), std::string::npos) << r.err;
}

// With --set, a case error found after the loader (here by the catenary builder: a height deviation
// at no dropper) names the file's own line, not a line of the rebuilt YAML, or the override that
// gave the value (issue 21).
TEST(Cli, ABuildersErrorWithSetNamesTheFilesLineOrTheOverride) {
    const std::string path = edited_case(temp_dir("set-lines"), source("tests/app/short_case.yaml"),
                                         {{"  mesh: { elements_between_droppers: 4 }\n",
                                           "  mesh: { elements_between_droppers: 4 }\n"
                                           "  defects:\n"
                                           "    contact_wire_height:\n"
                                           "      droppers:\n"
                                           "        - { position: \"1 m\", dz: \"2 mm\" }\n"}});
    const std::string key = "catenary.defects.contact_wire_height.droppers[0].position";
    const auto plain = run_cli("check " + path);  // without --set: the file's line 24
    EXPECT_EQ(plain.status, 2);
    EXPECT_NE(plain.err.find(path + ":24: " + key + ": no dropper within 1 cm of 1.000 m"), std::string::npos)
        << plain.err;
    // Three overrides: the rebuilt YAML has the entry two lines lower than the file.
    const auto set = run_cli("check " + path +
                             " --set \"simulation.speed=250 km/h\" --set \"simulation.time_step=1 ms\" --set catenary.spans=4");
    EXPECT_EQ(set.status, 2);
    EXPECT_NE(set.err.find(path + ":24: " + key + ": no dropper within 1 cm of 1.000 m"), std::string::npos)
        << set.err;
    const auto at = run_cli("check " + path + " --set \"" + key + "=2 m\"");
    EXPECT_EQ(at.status, 2);
    EXPECT_NE(at.err.find("--set " + key + "=2 m: no dropper within 1 cm of 2.000 m"), std::string::npos) << at.err;
    std::filesystem::remove_all(std::filesystem::path(path).parent_path());
}

TEST(Cli, UnwritableOutputDirectoryIsRefused) {
    const auto r = run_cli("run " + source("tests/app/short_case.yaml") + " -q -o /proc/railcosim-cannot-write");
    EXPECT_EQ(r.status, 4) << r.err;
    EXPECT_NE(r.err.find("/proc/railcosim-cannot-write"), std::string::npos) << r.err;
}

TEST(Cli, RunWritesSummaryAndCsvThatAgree) {
    const std::string dir = temp_dir("run");
    const auto r = run_cli("run " + source("tests/app/short_case.yaml") + " -q -o " + dir);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(slurp(dir + "/summary.json"));
    EXPECT_EQ(j["schema"], "railcosim.summary/1");
    EXPECT_TRUE(j["complete"].get<bool>());
    for (const char* k : {"mean_N", "std_N", "stat_max_N", "stat_min_N", "max_N", "min_N", "loss_of_contact_percent",
                          "max_uplift_at_support_m", "window_m", "en50367"})
        EXPECT_TRUE(j["pantographs"][0].contains(k)) << k;
    for (const char* k : {"wall_s", "simulated_s", "steps", "dofs", "real_time_factor", "initialisation_s"})
        EXPECT_TRUE(j["performance"].contains(k)) << k;
    // The CSV's filtered force inside the window gives the summary's mean and extremes.
    std::istringstream csv(slurp(dir + "/contact_force_reference.csv"));
    std::string line;
    std::getline(csv, line);
    EXPECT_EQ(line, "time_s,position_m,force_raw_N,force_filtered_N");  // plain CSV, no spaces
    {  // summary.json carries the commit `railcosim --version` prints (and results.h5, test_results_h5)
        std::smatch m;
        const std::string v = run_cli("--version").out;
        ASSERT_TRUE(std::regex_search(v, m, std::regex("\\(git ([0-9a-f]{40}|unknown)(, dirty)?\\)"))) << v;
        const auto js = nlohmann::json::parse(slurp(dir + "/summary.json"));
        EXPECT_EQ(js["railcosim_commit"].get<std::string>(), m[1].str() + (m[2].matched ? "-dirty" : ""));
    }
    const double from = j["pantographs"][0]["window_m"][0], to = j["pantographs"][0]["window_m"][1];
    double sum = 0, mx = -1e300, mn = 1e300;
    long n = 0;
    while (std::getline(csv, line)) {
        double t, x, raw, filt;
        ASSERT_EQ(std::sscanf(line.c_str(), "%lf, %lf, %lf, %lf", &t, &x, &raw, &filt), 4) << line;
        if (x < from || x > to) continue;
        sum += filt; mx = std::max(mx, filt); mn = std::min(mn, filt); ++n;
    }
    EXPECT_EQ(n, j["pantographs"][0]["samples"].get<long>());
    EXPECT_NEAR(sum / n, j["pantographs"][0]["mean_N"].get<double>(), 1e-9);
    EXPECT_EQ(mx, j["pantographs"][0]["max_N"].get<double>());
    EXPECT_EQ(mn, j["pantographs"][0]["min_N"].get<double>());
    // Nothing left behind under a temporary name.
    for (const auto& e : std::filesystem::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST(Cli, TwoRunsAreBitIdentical) {
    const std::string a = temp_dir("det-a"), b = temp_dir("det-b");
    ASSERT_EQ(run_cli("run " + source("tests/app/short_case.yaml") + " -q -o " + a).status, 0);
    ASSERT_EQ(run_cli("run " + source("tests/app/short_case.yaml") + " -q -o " + b).status, 0);
    EXPECT_EQ(slurp(a + "/contact_force_reference.csv"), slurp(b + "/contact_force_reference.csv"));
    // Every result is identical; only the measurements of the run in "performance" (wall-clock
    // timings, the process's peak memory) may differ.
    auto ja = nlohmann::json::parse(slurp(a + "/summary.json")), jb = nlohmann::json::parse(slurp(b + "/summary.json"));
    for (auto* j : {&ja, &jb})
        for (const char* k : {"wall_s", "real_time_factor", "initialisation_s", "peak_rss_MB"}) (*j)["performance"].erase(k);
    EXPECT_EQ(ja.dump(), jb.dump());
}

// output.sample_interval thins the outputs, not the assessment: the statistics come from the force
// at every time step (filtering samples taken every 5 ms would alias the force into them), and the
// CSV holds every 5th row of the full-rate one (1 ms steps), filtered column included.
TEST(Cli, SampleIntervalThinsTheOutputsNotTheStatistics) {
    const std::string dir = temp_dir("sampling");
    std::filesystem::create_directories(dir);
    { std::ofstream(dir + "/thin.yaml") << slurp(source("tests/app/short_case.yaml")) << "output: { sample_interval: \"5 ms\" }\n"; }
    ASSERT_EQ(run_cli("run " + source("tests/app/short_case.yaml") + " -q --no-report -o " + dir + "/full").status, 0);
    ASSERT_EQ(run_cli("run " + dir + "/thin.yaml -q --no-report -o " + dir + "/thin").status, 0);
    const auto jf = nlohmann::json::parse(slurp(dir + "/full/summary.json"));
    const auto jt = nlohmann::json::parse(slurp(dir + "/thin/summary.json"));
    EXPECT_EQ(jf["pantographs"].dump(), jt["pantographs"].dump());
    auto rows = [](const std::string& text) {
        std::vector<std::string> out;
        std::istringstream in(text);
        for (std::string line; std::getline(in, line);) out.push_back(line);
        return out;
    };
    const auto full = rows(slurp(dir + "/full/contact_force_reference.csv"));
    const auto thin = rows(slurp(dir + "/thin/contact_force_reference.csv"));
    ASSERT_GT(full.size(), 100u);
    ASSERT_EQ(thin.size(), 1 + (full.size() - 2) / 5 + 1);  // header, then samples 0, 5, 10, ...
    EXPECT_EQ(thin[0], full[0]);
    for (std::size_t k = 1; k < thin.size(); ++k) ASSERT_EQ(thin[k], full[1 + 5 * (k - 1)]) << "row " << k;
}

// A window that opens within two supports of the pantograph's start (the start transient) or closes
// within 4 filter periods of the end of the run (the filter's edge) is warned about; a window clear
// of both is not. short_case.yaml: 4 spans of 60 m from 0 m, 300 km/h (4 periods of 20 Hz: 16.7 m).
TEST(Cli, WarnsWhenTheWindowReachesTheStartTransientOrTheFilterEdge) {
    const std::string dir = temp_dir("window-warn");
    std::filesystem::create_directories(dir);
    const std::string base = slurp(source("tests/app/short_case.yaml"));
    const std::string from = "window: { spans: [2, 3] }";
    ASSERT_NE(base.find(from), std::string::npos);
    auto run_with_window = [&](const std::string& spans) {
        std::string text = base;
        text.replace(text.find(from), from.size(), "window: { spans: " + spans + " }");
        const std::string name = dir + "/w" + spans.substr(1, 1) + spans.substr(4, 1);
        { std::ofstream(name + ".yaml") << text; }
        // -q silences the progress, not the warnings (issue 22); summary.json keeps them with a code.
        const auto r = run_cli("run " + name + ".yaml -q --no-report -o " + name);
        EXPECT_EQ(r.status, 0) << r.err;
        std::string codes;
        const auto summary = nlohmann::json::parse(slurp(name + "/summary.json"));
        for (const auto& w : summary["warnings"]) {
            codes += w["code"].get<std::string>() + " ";
            EXPECT_NE(r.err.find("railcosim: warning: " + w["message"].get<std::string>()), std::string::npos) << r.err;
        }
        return std::pair{r.err, codes};
    };
    const auto [early, early_codes] = run_with_window("[2, 3]");
    const auto [clear, clear_codes] = run_with_window("[3, 3]");
    const auto [late, late_codes] = run_with_window("[3, 4]");
    // short_case.yaml's mesh is coarse for 300 km/h on purpose (a fast case): that warning in all three.
    EXPECT_EQ(early_codes, "mesh_coarse_for_speed window_start_transient ");
    EXPECT_EQ(clear_codes, "mesh_coarse_for_speed ");
    EXPECT_EQ(late_codes, "mesh_coarse_for_speed window_filter_edge ");
    EXPECT_NE(early.find("the start transient is in the statistics"), std::string::npos) << early;
    EXPECT_EQ(early.find("the filter's edge"), std::string::npos) << early;
    EXPECT_EQ(clear.find("the start transient"), std::string::npos) << clear;
    EXPECT_EQ(clear.find("the filter's edge"), std::string::npos) << clear;
    EXPECT_NE(late.find("the filter's edge is in the statistics"), std::string::npos) << late;
}

// Both streams redirected to one file: the lines come out in the order they were written (standard
// output line-buffered): the warning, then the table, then the last line "results in DIR".
TEST(Cli, StdoutAndStderrInOrderWhenRedirectedTogether) {
    const std::string dir = temp_dir("order");
    std::filesystem::create_directories(dir);
    std::string text = slurp(source("tests/app/short_case.yaml"));
    const std::string from = "window: { spans: [2, 3] }";
    ASSERT_NE(text.find(from), std::string::npos);  // opens within 2 supports of the start: a warning
    { std::ofstream(dir + "/c.yaml") << text; }
    const std::string log = dir + "/log.txt";
    const int raw = std::system((std::string(RAILCOSIM_BINARY) + " run " + dir + "/c.yaml -q --no-report -o " + dir +
                                 "/out > " + log + " 2>&1").c_str());
    ASSERT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0);
    const std::string all = slurp(log);
    const auto warning = all.find("railcosim: warning:"), table = all.find("\npantograph "), last = all.find("results in ");
    ASSERT_NE(warning, std::string::npos) << all;
    ASSERT_NE(table, std::string::npos) << all;
    ASSERT_NE(last, std::string::npos) << all;
    EXPECT_LT(warning, table) << all;
    EXPECT_LT(table, last) << all;
}

// The commit comes from git at build time, and from a tree without git (a source tarball) it is
// "unknown": cmake/git_info.cmake run on a directory that is no git checkout.
TEST(Cli, BuildInfoWithoutGitSaysUnknown) {
    const std::string dir = temp_dir("tarball");
    std::filesystem::create_directories(dir + "/src");
    const std::string out = dir + "/build_info.cpp";
    const std::string cmd = "cmake -DSRC=" + dir + "/src -DOUT=" + out + " -DVERSION=9.8.7 -P " +
                            source("cmake/git_info.cmake") + " > /dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const std::string text = slurp(out);
    EXPECT_NE(text.find("build_commit() { return \"unknown\"; }"), std::string::npos) << text;
    EXPECT_NE(text.find("build_dirty() { return false; }"), std::string::npos) << text;
    EXPECT_NE(text.find("build_version() { return \"9.8.7\"; }"), std::string::npos) << text;
}

// A window the pantograph never reaches gives no statistics: summary.json holds null, not zeros that
// read as results, EN 50367 is not passed, and the table says so.
TEST(Cli, WindowNeverReachedGivesNullStatistics) {
    const std::string dir = temp_dir("unreached");
    edited_case(dir, source("tests/app/short_case.yaml"),
                {{"simulation: { speed: \"300 km/h\", time_step: \"1 ms\" }",
                  "simulation: { speed: \"300 km/h\", time_step: \"1 ms\", end_position: \"100 m\" }"},
                 {"window: { spans: [2, 3] }", "window: { spans: [3, 4] }"}});
    const auto r = run_cli("run " + dir + "/case.yaml --no-report -o " + dir + "/out");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("no samples in the analysis window"), std::string::npos) << r.out;
    const auto j = nlohmann::json::parse(slurp(dir + "/out/summary.json"));
    const auto& p = j["pantographs"][0];
    EXPECT_EQ(p["samples"].get<long>(), 0);
    for (const char* k : {"mean_N", "std_N", "stat_max_N", "stat_min_N", "max_N", "min_N", "loss_of_contact_percent"})
        EXPECT_TRUE(p[k].is_null()) << k;
    EXPECT_FALSE(p["en50367"]["pass"].get<bool>());
}

// check writes nothing, so Ctrl-C ends it at once, also inside a long initialisation (200 spans),
// where the time loop's polling of the stop flag never comes.
TEST(Cli, SigintEndsCheckAtOnce) {
    const std::string dir = temp_dir("check-int");
    edited_case(dir, source("examples/en50318/300kmh.yaml"), {{"  spans: 10 ", "  spans: 200 "}});
    const std::string cmd = "sh -c '" + std::string(RAILCOSIM_BINARY) + " check " + dir +
                            "/case.yaml >/dev/null 2>&1 & pid=$!; sleep 1; kill -INT $pid; wait $pid'";
    const int raw = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(raw));
    EXPECT_EQ(WEXITSTATUS(raw), 128 + SIGINT);  // killed by the signal, not finished (0) or failed (2, 3)
}

// A straight contact wire (no zig-zag, no pre-sag) is a mechanism in the pinned initialisation model:
// it can turn about its own axis. check says so and what to give, rather than only "not positive
// definite" (user guide §2.3). A constant offset is as straight as none.
TEST(Cli, StraightContactWireIsExplained) {
    const std::string dir = temp_dir("straight");
    edited_case(dir, source("tests/app/short_case.yaml"),
                {{"stagger: [\"0.2 m\", \"-0.2 m\"]", "stagger: [\"0.2 m\", \"0.2 m\"]"}});
    const auto r = run_cli("check " + dir + "/case.yaml");
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find("is one straight line"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("catenary.stagger"), std::string::npos) << r.err;
}

// A contact wire that leaves the strip (stagger beyond half the strip) stops the run with a message
// saying when and where, keeps the results marked incomplete, and exits 3.
TEST(Cli, LostContactSearchStopsTheRunAndKeepsIncompleteResults) {
    const std::string dir = temp_dir("lost");
    std::string text = slurp(source("tests/app/short_case.yaml"));
    const std::string from = "stagger: [\"0.2 m\", \"-0.2 m\"]", to = "stagger: [\"0.2 m\", \"-0.9 m\"]";
    ASSERT_NE(text.find(from), std::string::npos);
    text.replace(text.find(from), from.size(), to);
    std::filesystem::create_directories(dir);
    { std::ofstream(dir + "/case.yaml") << text; }
    // A finished run first, in the same directory: its outputs must not survive the failed run.
    ASSERT_EQ(run_cli("run " + source("tests/app/short_case.yaml") + " -q --animation -o " + dir + "/out").status, 0);
    const auto r = run_cli("run " + dir + "/case.yaml -q --no-report -o " + dir + "/out");
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/out/report.html"));
    EXPECT_FALSE(std::filesystem::exists(dir + "/out/catenary.pvd"));
    EXPECT_NE(r.err.find("lost contact search"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("t = "), std::string::npos) << r.err;
    const auto j = nlohmann::json::parse(slurp(dir + "/out/summary.json"));
    EXPECT_FALSE(j["complete"].get<bool>());
    EXPECT_TRUE(std::filesystem::exists(dir + "/out/results.h5"));
}

// SIGINT / SIGTERM mid-run: the run stops at a step boundary, keeps its results marked incomplete,
// leaves no half-written (temporary) file and exits 130 / 143.
namespace {
void interrupt_run(const char* signal, int expected_status) {
    const std::string dir = temp_dir(std::string("sig") + signal);
    // The signal is sent once the time loop runs (its first progress line, at most 120 s), so that a
    // loaded machine still building the catenary does not end the process before the loop.
    std::filesystem::create_directories(dir);
    const std::string err = dir + ".err";
    const std::string cmd = "sh -c '" + std::string(RAILCOSIM_BINARY) + " run " +
                            source("examples/en50318/300kmh.yaml") + " -o " + dir + " >/dev/null 2>" + err +
                            " & pid=$!; i=0; until grep -q \"run 300kmh.yaml:\" " + err +
                            " || [ $i -ge 600 ]; do sleep 0.2; i=$((i+1)); done; sleep 1; kill -" + signal +
                            " $pid; wait $pid'";
    const int raw = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(raw)) << signal;
    EXPECT_EQ(WEXITSTATUS(raw), expected_status) << signal;
    const auto j = nlohmann::json::parse(slurp(dir + "/summary.json"));
    EXPECT_FALSE(j["complete"].get<bool>()) << signal;
    EXPECT_NE(j["stop_reason"].get<std::string>().find(std::string("SIG") + signal), std::string::npos);
    EXPECT_TRUE(std::filesystem::exists(dir + "/contact_force_reference.csv")) << signal;
    // Stopped before the end (before or inside the analysis window): EN 50367 is "not assessed",
    // never "pass" (issue 22), in summary.json and in the report.
    const auto& en = j["pantographs"][0]["en50367"];
    EXPECT_FALSE(en["pass"].get<bool>()) << signal;
    EXPECT_EQ(en["verdict"].get<std::string>(), "not assessed") << signal;
    EXPECT_FALSE(en["not_assessed_reason"].get<std::string>().empty()) << signal;
    EXPECT_TRUE(j["en50318_reference_case"].get<bool>());
    if (std::filesystem::exists(dir + "/report.html")) {
        const std::string html = slurp(dir + "/report.html");
        EXPECT_NE(html.find("NOT ASSESSED"), std::string::npos) << signal;
        EXPECT_EQ(html.find("overall pass"), std::string::npos) << signal;
        EXPECT_NE(html.find("EN 50318 reference case"), std::string::npos) << signal;
    }
    for (const auto& e : std::filesystem::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}
}  // namespace

TEST(Cli, SigintStopsCleanlyAndMarksResultsIncomplete) { interrupt_run("INT", 130); }
TEST(Cli, SigtermStopsCleanlyAndMarksResultsIncomplete) { interrupt_run("TERM", 143); }

// Two pantographs 40 m apart: each gets its own statistics and CSV; the trailing one, which the run
// ends before it leaves the window, is flagged as covering only part of it.
TEST(Cli, SeveralPantographsEachAssessedAndPartialWindowFlagged) {
    const std::string dir = temp_dir("two");
    const auto r = run_cli("run " + source("tests/app/two_pantographs.yaml") + " -q -o " + dir);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("WARNING: this pantograph covered only"), std::string::npos) << r.out;
    const auto j = nlohmann::json::parse(slurp(dir + "/summary.json"));
    ASSERT_EQ(j["pantographs"].size(), 2u);
    EXPECT_FALSE(j["pantographs"][0]["window_partial"].get<bool>());
    EXPECT_TRUE(j["pantographs"][1]["window_partial"].get<bool>());
    const double covered_to = j["pantographs"][1]["window_covered_m"][1];
    EXPECT_NEAR(covered_to, 200.0 - 40.0, 0.1);  // end position minus the offset
    EXPECT_LT(j["pantographs"][1]["samples"].get<long>(), j["pantographs"][0]["samples"].get<long>());
    EXPECT_TRUE(std::filesystem::exists(dir + "/contact_force_reference.csv"));
    EXPECT_TRUE(std::filesystem::exists(dir + "/contact_force_trailing.csv"));
}

// `run --realtime` (issue 19): the run is paced to the wall clock and its late steps counted in
// summary.json, with either catenary solver; the results are the unpaced run's bit for bit. The
// only timing asserted is the property pacing guarantees: the paced loop takes at least the
// simulated time (the run's whole wall time as well). The upper side, that it does not oversleep,
// is bounded by the lateness it reports plus a stated 0.1 s for the last wake-up (the scheduler's
// latency on a loaded shared machine; a missed deadline is counted, not hidden by this margin).
TEST(Cli, RealtimeRunIsPacedCountsItsLateStepsAndChangesNoResult) {
    const std::string cache = temp_dir("rt-modes");
    setenv("RAILCOSIM_MODE_CACHE", cache.c_str(), 1);  // the modal runs' modes computed once
    for (const char* solver : {"direct", "modal"}) {
        std::string set = std::string(" --set simulation.solver=") + solver;
        if (std::string(solver) == "modal") set += " --set \"simulation.modal_cutoff=60 Hz\"";
        const std::string a = temp_dir(std::string("rt-free-") + solver), b = temp_dir(std::string("rt-paced-") + solver);
        ASSERT_EQ(run_cli("run " + source("tests/app/short_case.yaml") + set + " -q --no-report -o " + a).status, 0);
        const auto t0 = std::chrono::steady_clock::now();
        const auto paced = run_cli("run " + source("tests/app/short_case.yaml") + set + " --realtime -q --no-report -o " + b);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ASSERT_EQ(paced.status, 0) << paced.err;
        EXPECT_EQ(slurp(a + "/contact_force_reference.csv"), slurp(b + "/contact_force_reference.csv")) << solver;
        const auto ja = nlohmann::json::parse(slurp(a + "/summary.json")), jb = nlohmann::json::parse(slurp(b + "/summary.json"));
        EXPECT_FALSE(ja.contains("realtime"));
        ASSERT_TRUE(jb.contains("realtime")) << jb.dump(2);
        const auto& rt = jb["realtime"];
        const double simulated = jb["performance"]["simulated_s"].get<double>();
        const long steps = rt["steps"].get<long>(), late = rt["late_steps"].get<long>();
        const double lateness = rt["max_lateness_s"].get<double>(), factor = rt["real_time_factor"].get<double>();
        EXPECT_EQ(steps, jb["performance"]["steps"].get<long>());
        EXPECT_GE(late, 0);
        EXPECT_LE(late, steps);
        EXPECT_GE(lateness, 0.0);
        EXPECT_EQ(lateness == 0.0, late == 0);
        EXPECT_GE(factor, 1.0);  // the paced loop: wall ≥ simulated
        EXPECT_GE(wall, simulated);
        EXPECT_LE(factor * simulated, simulated + lateness + 0.1);
        EXPECT_EQ(ja["pantographs"][0]["std_N"].get<double>(), jb["pantographs"][0]["std_N"].get<double>());
        std::printf("%s: %ld steps over %.3f s simulated, %.3f s wall for the command; paced loop real-time factor "
                    "%.4f, %ld late steps, max lateness %.3g s; unpaced real-time factor %.3f\n",
                    solver, steps, simulated, wall, factor, late, lateness,
                    ja["performance"]["real_time_factor"].get<double>());
    }
    // A campaign is many runs (with --jobs several at once): --realtime is refused with its reason.
    const auto campaign = run_cli("campaign " + source("tests/app/campaign_short.yaml") + " --realtime -q --jobs 2");
    EXPECT_EQ(campaign.status, 2) << campaign.err;
    EXPECT_NE(campaign.err.find("--realtime paces one run"), std::string::npos) << campaign.err;
    std::filesystem::remove_all(cache);
}
