// railcosim command line. Exit codes: 0 success; 1 `validate` found a quantity out of range;
// 2 bad input (case file or command line); 3 numerical failure during a run (results kept,
// marked incomplete); 4 cannot write output; 130/143 interrupted by SIGINT/SIGTERM.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "app/export.hpp"
#include "app/pipeline.hpp"
#include "app/validate.hpp"
#include "core/error.hpp"
#include "core/interrupt.hpp"
#include "io/case_loader.hpp"

namespace {

std::string default_examples_dir() {
    // build/bin/railcosim -> ../../examples; else the source tree this binary was built from.
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const auto cand = exe.parent_path().parent_path().parent_path() / "examples";
        if (std::filesystem::is_directory(cand / "en50318")) return cand.string();
    }
    return "examples";
}

}  // namespace

int main(int argc, char** argv) {
    using namespace railcosim;
    CLI::App cli{"railcosim — railway dynamics by co-simulation: pantograph–catenary interaction\n"
                 "(FE catenary, lumped-mass pantographs, penalty contact, EN 50367 / EN 50318 assessment)"};
    cli.set_version_flag("--version", std::string("railcosim ") + RAILCOSIM_VERSION);
    cli.require_subcommand(1);
    cli.footer("Exit codes: 0 ok, 1 validate: a quantity out of range, 2 bad input, 3 numerical failure, "
               "4 cannot write output, 130/143 stopped by SIGINT/SIGTERM (results kept, incomplete).\nRun 'railcosim SUBCOMMAND --help' for examples.");

    std::string case_path, out_dir = "out";
    bool quiet = false, json = false;

    auto* check = cli.add_subcommand("check", "Validate a case file and print the model summary");
    check->add_option("case", case_path, "case file (YAML)")->required();
    check->footer("Example: railcosim check examples/en50318/300kmh.yaml");

    auto* run = cli.add_subcommand("run", "Run a case; write DIR/summary.json, DIR/results.h5 and DIR/contact_force_<name>.csv");
    run->add_option("case", case_path, "case file (YAML)")->required();
    run->add_option("-o,--output", out_dir, "output directory")->capture_default_str();
    run->add_flag("-q,--quiet", quiet, "no progress output");
    run->footer("Example: railcosim run examples/en50318/300kmh.yaml -o out/en50318-300");

    auto* validate = cli.add_subcommand("validate", "Run a validation suite against a standard's reference case");
    std::string suite, examples = default_examples_dir();
    validate->add_option("suite", suite, "validation suite")->required()->check(CLI::IsMember({"en50318"}));
    validate->add_flag("--json", json, "print the result as JSON");
    validate->add_option("--examples", examples, "examples directory")->capture_default_str();
    validate->add_option("-o,--output", out_dir, "output directory for the runs")->capture_default_str();
    validate->add_flag("-q,--quiet", quiet, "no progress output");
    validate->footer("Example: railcosim validate en50318 --json");

    auto* exp = cli.add_subcommand("export", "Write selected channels of DIR/results.h5 to CSV");
    std::string export_dir, channels, export_out;
    exp->add_option("dir", export_dir, "output directory of a run (holds results.h5)")->required();
    exp->add_option("--channels", channels,
                    "comma-separated dataset paths of results.h5 (1-D datasets, or <2-D dataset>/<column>)")
        ->required();
    exp->add_option("-o,--output", export_out, "CSV file to write (default: standard output)");
    exp->footer("Example: railcosim export out/en50318-300 --channels "
                "pantographs/reference/time,pantographs/reference/force_filtered -o force.csv\n"
                "Channels and units: docs/results-format.md; a wrong name lists the available channels.");

    install_stop_signal_handlers();
    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = cli.exit(e);
        return code == 0 ? 0 : 2;
    }

    try {
        if (*check) {
            const app::Prepared p = app::prepare(case_path);
            std::fputs(app::model_summary(p).c_str(), stdout);
            return 0;
        }
        if (*run) {
            const io::Summary s = app::run_case(case_path, out_dir, quiet);
            std::fputs(app::statistics_table(s).c_str(), stdout);
            std::printf("results in %s\n", out_dir.c_str());
            return 0;
        }
        if (*exp) {
            app::export_channels(export_dir, app::split_channels(channels), export_out);
            return 0;
        }
        if (*validate) return app::run_en50318_validation(examples, out_dir, json, quiet || json);
    } catch (const InputError& e) {
        std::fprintf(stderr, "railcosim: error: %s\n", e.what());
        return 2;
    } catch (const Interrupted& e) {
        std::fprintf(stderr, "railcosim: %s\n", e.what());
        return 128 + e.signal();  // 130 for SIGINT, 143 for SIGTERM
    } catch (const NumericalError& e) {
        std::fprintf(stderr, "railcosim: numerical failure: %s\n", e.what());
        return 3;
    } catch (const std::runtime_error& e) {
        std::fprintf(stderr, "railcosim: error: %s\n", e.what());
        return 4;
    } catch (const std::exception& e) {  // a bug: say so, never abort silently
        std::fprintf(stderr, "railcosim: internal error (please report): %s\n", e.what());
        return 3;
    }
    return 0;
}
