// summary.json "modal" and `run -v` (issue 19, docs/results-format.md): a modal run reports the
// solver as it ran: the mode count, the highest retained frequency, the cut-off and what set it
// (the case or the default rule, with the rule's terms), whether the modes came from the cache
// (its file and key) or were computed, the mode computation's CPU and wall time, the basis's
// memory and the residual columns. The mode count must be the one `railcosim check` gives (its
// Sturm count below the cut-off), for the rule's cut-off and for a case's own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

using railcosim::test::run_cli;
using railcosim::test::slurp;
using railcosim::test::source;

namespace {

// "modal: <m> modes below <f> Hz" of `railcosim check` (app::modal_summary).
std::pair<long, double> check_modes(const std::string& sets) {
    const auto r = run_cli("check " + source("tests/app/short_case.yaml") + " --set simulation.solver=modal" + sets);
    EXPECT_EQ(r.status, 0) << r.err;
    std::smatch m;
    const std::string text = r.out + r.err;
    if (!std::regex_search(text, m, std::regex(R"(modal: (\d+) modes below ([0-9.]+) Hz)"))) {
        ADD_FAILURE() << "no mode count in check's output:\n" << text;
        return {-1, 0.0};
    }
    return {std::stol(m[1]), std::stod(m[2])};
}

nlohmann::json run_modal(const std::string& dir, const std::string& sets, std::string* err = nullptr) {
    const auto r = run_cli("run " + source("tests/app/short_case.yaml") + " --set simulation.solver=modal" + sets +
                           " -v --no-report -o " + dir);
    EXPECT_EQ(r.status, 0) << r.err;
    if (err) *err = r.err;
    return nlohmann::json::parse(slurp(dir + "/summary.json"));
}

}  // namespace

TEST(CliModal, SummaryReportsTheSolverAsRun) {
    namespace fs = std::filesystem;
    const fs::path base = fs::temp_directory_path() / ("railcosim-test-" + std::to_string(::getpid()) + "-modal-summary");
    fs::remove_all(base);
    fs::create_directories(base / "cache");
    const std::string cache = (base / "cache").string();
    setenv("RAILCOSIM_MODE_CACHE", cache.c_str(), 1);  // the runs' child processes inherit it

    // The default rule's cut-off: computed on the first run, read from the cache on the second.
    const auto [m_rule, f_rule] = check_modes("");
    std::string err;
    const nlohmann::json a = run_modal((base / "a").string(), "", &err);
    ASSERT_TRUE(a.contains("modal")) << a.dump(2);
    const nlohmann::json& ma = a["modal"];
    std::printf("rule: check %ld modes below %.1f Hz; run: %d modes, highest %.3f Hz, computed in %.2f s CPU (%.2f s wall), "
                "%.1f MB, %ld residual columns\n",
                m_rule, f_rule, ma["modes"].get<int>(), ma["highest_hz"].get<double>(), ma["compute_cpu_s"].get<double>(),
                ma["compute_wall_s"].get<double>(), ma["basis_MB"].get<double>(), ma["residual_columns"].get<long>());
    EXPECT_EQ(ma["modes"].get<long>(), m_rule);
    EXPECT_EQ(ma["cutoff_hz"].get<double>(), f_rule);
    EXPECT_EQ(ma["cutoff_source"], "rule");
    EXPECT_EQ(ma["rule"]["cutoff_hz"].get<double>(), f_rule);
    // The rule is the larger of its terms, rounded up to a whole hertz.
    const double larger = std::max(ma["rule"]["filter_term_hz"].get<double>(), ma["rule"]["dropper_f_max_hz"].get<double>());
    EXPECT_EQ(ma["rule"]["cutoff_hz"].get<double>(), std::ceil(larger));
    EXPECT_EQ(ma["rule"]["filter_term_hz"].get<double>(),
              std::max(ma["rule"]["doppler_hz"].get<double>(), ma["rule"]["floor_hz"].get<double>()));
    EXPECT_GT(ma["highest_hz"].get<double>(), 0.0);
    EXPECT_LT(ma["highest_hz"].get<double>(), f_rule);
    EXPECT_EQ(ma["source"], "computed");
    EXPECT_GT(ma["compute_cpu_s"].get<double>(), 0.0);
    EXPECT_GT(ma["compute_wall_s"].get<double>(), 0.0);
    const std::string file = ma["cache_file"].get<std::string>(), key = ma["cache_key"].get<std::string>();
    EXPECT_EQ(key.size(), 16u);
    EXPECT_EQ(fs::path(file).parent_path(), fs::path(cache));
    EXPECT_EQ(fs::path(file).filename().string(), "modes-" + key + ".bin");
    EXPECT_TRUE(fs::exists(file));
    // Φᵀ (n·m doubles) and ω (m).
    const double n = a["performance"]["dofs"].get<double>(), m = ma["modes"].get<double>();
    EXPECT_DOUBLE_EQ(ma["basis_MB"].get<double>(), 8.0 * (n * m + m) / 1e6);
    // Every residual column is one solve with the factorised K.
    EXPECT_GT(ma["residual_columns"].get<long>(), 0);
    EXPECT_EQ(ma["residual_solves"].get<long>(), ma["residual_columns"].get<long>());
    EXPECT_EQ(ma["residual_solves"].get<long>(), a["performance"]["solves"].get<long>());
    EXPECT_GT(a["performance"]["peak_rss_MB"].get<double>(), ma["basis_MB"].get<double>() / 1.048576);
    EXPECT_NE(err.find("modal: " + std::to_string(m_rule) + " modes below"), std::string::npos) << err;
    EXPECT_NE(err.find("modal: modes computed"), std::string::npos) << err;

    const nlohmann::json b = run_modal((base / "b").string(), "", &err);
    const nlohmann::json& mb = b["modal"];
    EXPECT_EQ(mb["source"], "cache");
    EXPECT_EQ(mb["cache_file"], file);
    EXPECT_EQ(mb["cache_key"], key);
    EXPECT_EQ(mb["cache_rejected"], "");
    EXPECT_EQ(mb["compute_cpu_s"].get<double>(), 0.0);
    EXPECT_EQ(mb["compute_wall_s"].get<double>(), 0.0);
    EXPECT_EQ(mb["modes"], ma["modes"]);
    EXPECT_EQ(mb["highest_hz"], ma["highest_hz"]);
    EXPECT_EQ(b["pantographs"][0]["std_N"], a["pantographs"][0]["std_N"]);  // the same modes, the same run
    EXPECT_NE(err.find("modal: modes read from the cache " + file + " (key " + key + ")"), std::string::npos) << err;

    // The case's own cut-off.
    const auto [m_case, f_case] = check_modes(" --set \"simulation.modal_cutoff=60 Hz\"");
    const nlohmann::json c = run_modal((base / "c").string(), " --set \"simulation.modal_cutoff=60 Hz\"");
    const nlohmann::json& mc = c["modal"];
    std::printf("case: check %ld modes below %.1f Hz; run %d modes, highest %.3f Hz\n", m_case, f_case, mc["modes"].get<int>(),
                mc["highest_hz"].get<double>());
    EXPECT_EQ(f_case, 60.0);
    EXPECT_EQ(mc["modes"].get<long>(), m_case);
    EXPECT_EQ(mc["cutoff_hz"].get<double>(), 60.0);
    EXPECT_EQ(mc["cutoff_source"], "case");
    EXPECT_EQ(mc["rule"]["cutoff_hz"].get<double>(), f_rule);  // the rule's terms reported all the same
    EXPECT_NE(mc["cache_key"], key);
    EXPECT_LT(mc["modes"].get<long>(), m_rule);

    // The direct solver has no "modal".
    const auto d = run_cli("run " + source("tests/app/short_case.yaml") + " -q --no-report -o " + (base / "d").string());
    ASSERT_EQ(d.status, 0) << d.err;
    EXPECT_FALSE(nlohmann::json::parse(slurp((base / "d" / "summary.json").string())).contains("modal"));
    unsetenv("RAILCOSIM_MODE_CACHE");
    fs::remove_all(base);
}
