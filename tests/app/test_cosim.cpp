// Co-simulation end to end (issue: multibody engine and FE–MB co-simulation): the pantographs on
// the multibody engine, in this process and in a second process through shared memory.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_runner.hpp"

using railcosim::test::run_cli;
using railcosim::test::slurp;
using railcosim::test::source;

namespace {

std::string temp_dir(const std::string& tag) {
    const auto d = std::filesystem::temp_directory_path() / ("railcosim-cosim-" + tag + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d.string();
}

// The summary without the wall-clock fields (which differ run to run).
nlohmann::json physics(const std::string& summary_path) {
    nlohmann::json j = nlohmann::json::parse(slurp(summary_path));
    j.erase("performance");
    j.erase("date_utc");
    j.erase("command");
    return j;
}

// Segments this FE process (pid) may have created: "/dev/shm/railcosim-<pid>-<hex>".
int leftover_segments(long pid) {
    int n = 0;
    const std::string prefix = "railcosim-" + std::to_string(pid) + "-";
    for (const auto& e : std::filesystem::directory_iterator("/dev/shm"))
        if (e.path().filename().string().rfind(prefix, 0) == 0) ++n;
    return n;
}

}  // namespace

// In-process and two-process co-simulation give the same bits (the same MB code on the same
// case, records copied byte for byte), and both stay close to the monolithic solution.
TEST(Cosim, InProcessAndTwoProcessRunsAreBitIdentical) {
    const std::string dir = temp_dir("bits");
    const std::string kase = source("tests/app/short_case.yaml");
    for (const char* mode : {"none", "in-process", "processes"}) {
        const auto r = run_cli("run " + kase + " -q --no-report --cosim " + mode + " -o " + dir + "/" + mode);
        ASSERT_EQ(r.status, 0) << mode << ": " << r.err;
    }
    EXPECT_EQ(slurp(dir + "/in-process/contact_force_reference.csv"), slurp(dir + "/processes/contact_force_reference.csv"));
    EXPECT_EQ(physics(dir + "/in-process/summary.json"), physics(dir + "/processes/summary.json"));
    // Against the pantograph solved with the catenary (the short case is coarse: 1 ms steps).
    const auto mono = physics(dir + "/none/summary.json")["pantographs"][0];
    const auto co = physics(dir + "/in-process/summary.json")["pantographs"][0];
    for (const char* q : {"mean_N", "std_N", "stat_max_N", "max_N", "min_N"})
        EXPECT_NEAR(co[q].get<double>(), mono[q].get<double>(), 0.01 * std::abs(mono[q].get<double>())) << q;
    std::filesystem::remove_all(dir);
}

// Two co-simulations at the same time use separate channels and give the same results.
TEST(Cosim, TwoRunsAtTheSameTimeDoNotInterfere) {
    const std::string dir = temp_dir("two");
    const std::string kase = source("tests/app/short_case.yaml");
    auto one = [&](const std::string& out) { return run_cli("run " + kase + " -q --no-report --cosim processes -o " + out); };
    railcosim::test::CliResult a, b;
    std::thread ta([&] { a = one(dir + "/a"); });
    std::thread tb([&] { b = one(dir + "/b"); });
    ta.join();
    tb.join();
    ASSERT_EQ(a.status, 0) << a.err;
    ASSERT_EQ(b.status, 0) << b.err;
    EXPECT_EQ(slurp(dir + "/a/contact_force_reference.csv"), slurp(dir + "/b/contact_force_reference.csv"));
    std::filesystem::remove_all(dir);
}

namespace {

struct KillOutcome {
    int status = -1;          // exit status of the survivor (FE: the run; MB: -1 if it was not ours)
    double stop_s = 0.0;      // from the kill to the survivor's end
    std::string err;          // stderr of the run (both processes write there)
    long fe_pid = 0;
    std::string dir;
};

// Starts a two-process run of the EN 50318 300 km/h case, waits until the MB process exists and
// the run is under way, kills one side with SIGKILL and times how long the other takes to stop.
KillOutcome kill_one_side(const std::string& tag, bool kill_mb) {
    const std::string dir = temp_dir(tag);
    const std::string script = dir + "/kill.sh";
    {
        std::ofstream f(script);
        f << "#!/bin/sh\n"
          << RAILCOSIM_BINARY << " run " << source("examples/en50318/300kmh.yaml") << " -q --no-report --cosim processes -o "
          << dir << "/out 2> " << dir << "/err &\n"
          << "fe=$!\necho $fe > " << dir << "/fe.pid\n"
          << "for i in $(seq 1 200); do mb=$(pgrep -P $fe -f mb-peer); [ -n \"$mb\" ] && break; sleep 0.05; done\n"
          << "sleep 3\n"  // well into the time loop (the catenary is built and initialised first)
          << (kill_mb ? "kill -9 $mb\nt0=$(date +%s%N)\nwait $fe\nst=$?\n"
                      : "kill -9 $fe\nt0=$(date +%s%N)\nwhile kill -0 $mb 2>/dev/null; do sleep 0.01; done\nst=0\n")
          << "t1=$(date +%s%N)\necho $st $(( (t1 - t0) / 1000000 )) > " << dir << "/outcome\n";
    }
    const int raw = std::system(("sh " + script).c_str());
    EXPECT_TRUE(WIFEXITED(raw));
    KillOutcome o;
    std::istringstream in(slurp(dir + "/outcome"));
    long ms = 0;
    in >> o.status >> ms;
    o.stop_s = static_cast<double>(ms) * 1e-3;
    o.err = slurp(dir + "/err");
    o.fe_pid = std::stol(slurp(dir + "/fe.pid"));
    o.dir = dir;
    return o;
}

}  // namespace

// The MB process dies mid-run: the FE side stops with a clear error within 5 s (exit 3, the
// numerical-failure status), keeps its results marked incomplete, and no segment is left.
TEST(Cosim, KilledMbProcessStopsTheFeSideWithinFiveSeconds) {
    const KillOutcome o = kill_one_side("killmb", true);
    EXPECT_EQ(o.status, 3) << o.err;
    EXPECT_LT(o.stop_s, 5.0);
    EXPECT_NE(o.err.find("MB process"), std::string::npos) << o.err;
    EXPECT_NE(o.err.find("SIGKILL"), std::string::npos) << o.err;
    EXPECT_EQ(leftover_segments(o.fe_pid), 0);
    // The results so far are written and marked incomplete, with the reason.
    const auto j = nlohmann::json::parse(slurp(o.dir + "/out/summary.json"));
    EXPECT_FALSE(j["complete"].get<bool>());
    EXPECT_NE(j["stop_reason"].get<std::string>().find("multibody side failed"), std::string::npos) << j["stop_reason"];
    EXPECT_TRUE(std::filesystem::exists(o.dir + "/out/contact_force_reference.csv"));
}

// Ctrl-C (SIGINT to the run) in a two-process run: the run stops at the next step, finishes the MB
// process through the channel, keeps its results marked incomplete and exits 130, as a monolithic
// run does; the MB process (which ignores SIGINT itself) ends with it.
TEST(Cosim, SigintStopsATwoProcessRunCleanly) {
    const std::string dir = temp_dir("sigint");
    const std::string cmd = "sh -c '" + std::string(RAILCOSIM_BINARY) + " run " + source("examples/en50318/300kmh.yaml") +
                            " -q --no-report --cosim processes -o " + dir + "/out 2>" + dir +
                            "/err & pid=$!; sleep 3; mb=$(pgrep -P $pid -f mb-peer); kill -INT $pid; wait $pid; st=$?; "
                            "sleep 0.5; if [ -n \"$mb\" ] && kill -0 $mb 2>/dev/null; then exit 99; fi; exit $st'";
    const int raw = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(raw));
    EXPECT_EQ(WEXITSTATUS(raw), 130) << slurp(dir + "/err");
    const auto j = nlohmann::json::parse(slurp(dir + "/out/summary.json"));
    EXPECT_FALSE(j["complete"].get<bool>());
    EXPECT_NE(j["stop_reason"].get<std::string>().find("SIGINT"), std::string::npos);
    std::filesystem::remove_all(dir);
}

// The FE process dies mid-run: the MB process stops with a clear error within 5 s, and no segment
// is left.
TEST(Cosim, KilledFeProcessStopsTheMbSideWithinFiveSeconds) {
    const KillOutcome o = kill_one_side("killfe", false);
    EXPECT_LT(o.stop_s, 5.0);
    EXPECT_NE(o.err.find("FE process"), std::string::npos) << o.err;
    EXPECT_EQ(leftover_segments(o.fe_pid), 0);
}

// A peer started by hand with a channel that is not a railcosim channel is refused clearly.
TEST(Cosim, MbPeerRefusesABadChannelName) {
    const std::string kase = source("tests/app/short_case.yaml");
    const auto r = run_cli("mb-peer --channel /not-a-channel --case-sha256 $(sha256sum " + kase + " | cut -c1-64) " + kase);
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find("not-a-channel"), std::string::npos) << r.err;
    // The case the FE side loaded must be the one the MB side loads.
    const auto s = run_cli("mb-peer --channel /not-a-channel --case-sha256 0123 " + kase);
    EXPECT_NE(s.status, 0);
    EXPECT_NE(s.err.find("case file changed"), std::string::npos) << s.err;
}
