// The HTML report (tools/report.py): through app::generate_report, and through the CLI.
//
// The CLI test expects a `report` subcommand wired by the lead: `railcosim report DIR` runs
// tools/report.py on DIR, exits 0 and leaves DIR/report.html; on a directory without summary.json
// it exits non-zero and says what is missing on stderr. It is skipped (GTEST_SKIP) while
// `railcosim report --help` fails, i.e. until the subcommand exists.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "app/report.hpp"
#include "cli_runner.hpp"

using railcosim::test::run_cli;
using railcosim::test::slurp;
using railcosim::test::source;
namespace fs = std::filesystem;

namespace {

int count(const std::string& text, const std::string& what) {
    int n = 0;
    for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + what.size())) ++n;
    return n;
}

bool python_has_packages() {
    return std::system("/usr/bin/python3 -c 'import numpy, matplotlib, h5py' > /dev/null 2>&1") == 0;
}

class Report : public ::testing::Test {
protected:
    static inline std::string run_dir;  // one run of the short case shared by the tests
    static void SetUpTestSuite() {
        run_dir = (fs::temp_directory_path() / ("railcosim-report-" + std::to_string(::getpid()))).string();
        fs::remove_all(run_dir);
        const auto r = run_cli("run " + source("tests/app/short_case.yaml") + " -q -o " + run_dir);
        if (r.status != 0) run_dir.clear();
    }
    static void TearDownTestSuite() {
        if (!run_dir.empty()) fs::remove_all(run_dir);
    }
    void SetUp() override {
        if (!python_has_packages()) GTEST_SKIP() << "/usr/bin/python3 lacks numpy/matplotlib/h5py";
        ASSERT_FALSE(run_dir.empty()) << "railcosim run of tests/app/short_case.yaml failed";
    }
    // A copy of the run's directory (without any report) to work on.
    std::string copy(const std::string& name) {
        const fs::path d = fs::path(run_dir).parent_path() / (fs::path(run_dir).filename().string() + "-" + name);
        fs::remove_all(d);
        fs::create_directories(d);
        fs::copy_file(fs::path(run_dir) / "summary.json", d / "summary.json");
        if (fs::exists(fs::path(run_dir) / "results.h5")) fs::copy_file(fs::path(run_dir) / "results.h5", d / "results.h5");
        return d.string();
    }
};

void expect_self_contained_report(const std::string& dir) {
    ASSERT_TRUE(fs::exists(dir + "/report.html"));
    EXPECT_FALSE(fs::exists(dir + "/report.html.tmp"));
    const std::string html = slurp(dir + "/report.html");
    EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
    EXPECT_NE(html.find("short test case"), std::string::npos);                     // case name
    EXPECT_NE(html.find("EN 50367"), std::string::npos);                            // criteria table
    EXPECT_NE(html.find("Run complete"), std::string::npos);                        // banner
    EXPECT_EQ(html.find("src=\"http"), std::string::npos);                          // nothing external
    EXPECT_EQ(html.find("<link"), std::string::npos);
}

TEST_F(Report, SummaryOnlyOrFromTheRunsResults) {
    const std::string dir = copy("as-run");
    ASSERT_EQ(railcosim::app::generate_report(dir, RAILCOSIM_SOURCE_DIR, true), 0);
    expect_self_contained_report(dir);
    // `railcosim run` writes results.h5, so the report has every section and figure of the issue:
    // force against distance, histogram, spectrum, head height, uplift per support, dropper envelope.
    ASSERT_TRUE(fs::exists(dir + "/results.h5"));
    const std::string html = slurp(dir + "/report.html");
    EXPECT_EQ(count(html, "<img alt="), 6);
    EXPECT_EQ(count(html, "<figcaption>"), 6);
    for (const char* s : {"Contact force", "Histogram", "power spectral density", "Vertical amplitude in the window",
                          "Largest upward displacement", "Minimum and maximum force of each", "EN 50367",
                          "input SHA-256"})
        EXPECT_NE(html.find(s), std::string::npos) << s;
    fs::remove_all(dir);
}

TEST_F(Report, FullReportFromResultsH5) {
    // A results.h5 in the layout the report reads, built from the run's CSV channel.
    const std::string dir = copy("full");
    fs::remove(dir + "/results.h5");
    const std::string py =
        "import numpy as np, h5py\n"
        "d = np.loadtxt('" + run_dir + "/contact_force_reference.csv', delimiter=',', skiprows=1)\n"
        "t, s, fr, ff = d.T\n"
        "with h5py.File('" + dir + "/results.h5', 'w') as f:\n"
        "    f.attrs['case_name'] = 'short test case'; f.attrs['date_utc'] = '2025-01-01T00:00:00Z'\n"
        "    f.attrs['complete'] = 1\n"
        "    g = f.create_group('pantographs/reference')\n"
        "    g['time'] = t; g['position'] = s; g['force_raw'] = fr; g['force_filtered'] = ff\n"
        "    g['head_height'] = 5.3 + 0.0002 * (ff - ff.mean())\n"
        "    f['supports/position'] = np.arange(0.0, 241.0, 60.0)\n"
        "    f['supports/max_uplift'] = np.array([0.01, 0.05, 0.04, 0.045, 0.01])\n"
        "    f['catenary/time'] = np.linspace(0, 2.8, 50)\n"
        "    f['catenary/dropper_force'] = 200 + 50 * np.sin(np.outer(np.arange(50), np.arange(36)))\n";
    const std::string script = dir + "/make_h5.py";
    { std::ofstream(script) << py; }
    ASSERT_EQ(std::system(("/usr/bin/python3 " + script).c_str()), 0);
    ASSERT_EQ(railcosim::app::generate_report(dir, RAILCOSIM_SOURCE_DIR, true), 0);
    expect_self_contained_report(dir);
    const std::string html = slurp(dir + "/report.html");
    EXPECT_EQ(count(html, "<img alt="), 6);  // force, histogram, PSD, head height, uplift, dropper envelope
    EXPECT_EQ(count(html, "data:image/png;base64,"), 6);
    EXPECT_EQ(count(html, "<figcaption>"), 6);
    for (const char* s : {"in N²/Hz", "2025-01-01T00:00:00Z", "Vertical amplitude in the window", "limit 80 mm",
                          "Minimum and maximum force of each of the 36", "Largest upward displacement"})
        EXPECT_NE(html.find(s), std::string::npos) << s;
    fs::remove_all(dir);
}

TEST_F(Report, MissingInputsGiveAnErrorStatus) {
    const std::string nowhere = (fs::temp_directory_path() / "railcosim-report-no-such-dir").string();
    fs::remove_all(nowhere);
    EXPECT_EQ(railcosim::app::generate_report(nowhere, RAILCOSIM_SOURCE_DIR, true), 2);
    const std::string empty = copy("empty");
    fs::remove(empty + "/summary.json");
    EXPECT_EQ(railcosim::app::generate_report(empty, RAILCOSIM_SOURCE_DIR, true), 2);
    EXPECT_FALSE(fs::exists(empty + "/report.html"));
    fs::remove_all(empty);
    EXPECT_EQ(railcosim::app::generate_report(run_dir, "/nonexistent-source-dir", true), 127);
}

TEST_F(Report, CliReportSubcommand) {
    const auto help = run_cli("report --help");
    ASSERT_EQ(help.status, 0);
    EXPECT_NE(help.out.find("Example: railcosim report"), std::string::npos) << help.out;
    const std::string dir = copy("cli");
    const auto r = run_cli("report " + dir);
    ASSERT_EQ(r.status, 0) << r.err;
    expect_self_contained_report(dir);
    const auto bad = run_cli("report " + dir + "/no-such-subdir");
    EXPECT_NE(bad.status, 0);
    EXPECT_NE(bad.err.find("no-such-subdir"), std::string::npos) << bad.err;
    fs::remove_all(dir);
}

}  // namespace
