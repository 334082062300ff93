// The modal catenary solver (simulation.solver: modal; fem/modal_integrator.hpp,
// docs/modal-solver.md) against the direct solver at the same mesh and step, and its mode cache.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sstream>
#include <unistd.h>

#include "app/pipeline.hpp"
#include "app/validate.hpp"
#include "core/error.hpp"
#include "fem/modal.hpp"
#include "fem/modal_cache.hpp"
#include "fem/modal_integrator.hpp"
#include "fem/nonlinear.hpp"
#include "fem/solver.hpp"
#include "geometry/track_factory.hpp"
#include "io/case_loader.hpp"
#include "models/simulation.hpp"
#include "modal_case_run.hpp"

using namespace railcosim;

namespace {
const std::string kEn50318 = std::string(RAILCOSIM_SOURCE_DIR) + "/examples/en50318/";

double max_abs_difference(const std::vector<double>& a, const std::vector<double>& b) {
    double worst = 0.0;
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
    return worst;
}

// The EN 50318 case on 3 spans with 4 elements between droppers: small enough for every mode.
struct Small {
    Case kase;
    std::unique_ptr<geometry::TrackGeometry> track;
    models::CatenaryModel cat;
    Small() {
        kase = io::load_case(kEn50318 + "300kmh.yaml");
        kase.catenary.spans = 3;
        kase.catenary.mesh.elements_between_droppers = 4;
        kase.simulation.start_position = 0.0;
        kase.simulation.end_position = 170.0;
        kase.output.catenary_nodes = CatenaryNodes::None;
        track = geometry::make_track(kase.track);
        cat = models::build_catenary(kase.catenary, *track);
    }
};
}  // namespace

// With the modes up to 1000 Hz (nearly all of this small model's) the modal run is the direct
// run: the retained modes are integrated by the same Newmark rule, the truncated ones are stiff
// and quasi-static (their residual flexibility is exact). The contact force agrees to 2.1e-4 N
// (1.7e-6 of the static force; measured 2.06e-4 N on 2026-12-24) over 2 s at 300 km/h, droppers
// going slack on the way: what is left is the inertia of the 78 modes above 1000 Hz.
TEST(ModalRun, NearlyAllModesGiveTheDirectRun) {
    Small s;
    setenv("RAILCOSIM_MODE_CACHE", "", 1);  // no cache for this test
    const models::RunResult direct = models::run_pantograph_catenary(s.kase, *s.track, s.cat);
    s.kase.simulation.solver = CatenarySolverKind::Modal;
    s.kase.simulation.modal_cutoff = 1000.0;
    const models::RunResult modal = models::run_pantograph_catenary(s.kase, *s.track, s.cat);
    ASSERT_TRUE(direct.complete) << direct.stop_reason;
    ASSERT_TRUE(modal.complete) << modal.stop_reason;
    const double diff = max_abs_difference(direct.pantographs[0].force_N, modal.pantographs[0].force_N);
    std::printf("%d DOFs, %d modes below %.0f Hz (%.2f s): max |F_modal - F_direct| = %.3g N over %zu samples\n",
                direct.stats.dofs, modal.stats.modal.modes, modal.stats.modal.cutoff_hz, modal.stats.modal.seconds, diff,
                direct.pantographs[0].force_N.size());
    EXPECT_LT(diff, 2.5e-4);
}

// models::RunControls::modal_basis_cutoff_hz (the cut-off sweep's shared basis): the modes below
// 60 Hz taken from a basis computed up to 120 Hz give the run of a basis computed at 60 Hz: the same
// mode count, and the contact force to the Lanczos tolerance's effect (other windows, other bits).
TEST(ModalRun, ModesFromAHigherCutoffBasisGiveTheOwnBasisRun) {
    Small s;
    setenv("RAILCOSIM_MODE_CACHE", "", 1);
    s.kase.simulation.end_position = 50.0;  // 0.6 s at 300 km/h
    s.kase.simulation.solver = CatenarySolverKind::Modal;
    s.kase.simulation.modal_cutoff = 60.0;
    const models::RunResult own = models::run_pantograph_catenary(s.kase, *s.track, s.cat);
    models::RunControls controls;
    controls.modal_basis_cutoff_hz = 120.0;
    const models::RunResult shared = models::run_pantograph_catenary(s.kase, *s.track, s.cat, {}, controls);
    ASSERT_TRUE(own.complete) << own.stop_reason;
    ASSERT_TRUE(shared.complete) << shared.stop_reason;
    EXPECT_EQ(own.stats.modal.modes, shared.stats.modal.modes);
    EXPECT_EQ(shared.stats.modal.cutoff_hz, 60.0);
    EXPECT_LT(shared.stats.modal.highest_hz, 60.0);
    const double diff = max_abs_difference(own.pantographs[0].force_N, shared.pantographs[0].force_N);
    std::printf("%d modes below 60 Hz (highest %.4f Hz) from their own basis and from the 120 Hz basis: max |dF| = %.3g N "
                "over %zu samples\n", own.stats.modal.modes, shared.stats.modal.highest_hz, diff,
                own.pantographs[0].force_N.size());
    EXPECT_LT(diff, 2e-9);  // measured 6.66e-10 N (2026-12-25), 673 modes
}

// Issue 19's speed route "drop the modes the vertical loads cannot excite", sized before it is
// built: on the small catenary, the modes below 127 Hz whose largest vertical amplitude on the
// contact wire (where the contact force and the droppers' lower ends act) is below a share r of
// their largest translation anywhere. A study (DISABLED_): it prints the counts, it checks nothing.
TEST(ModalRun, DISABLED_ModesWithLittleVerticalContactWireMotion) {
    Small s;
    const fem::FeSystem sys = fem::assemble(s.cat.fe);
    fem::ModalOptions o;
    o.cutoff_hz = 127.0;
    const fem::ModalBasis b = fem::compute_modes(sys, o);
    std::vector<int> cw_z, translations;
    for (int beam : s.cat.contact_wires[0].beams)
        for (int node : {s.cat.fe.beams[static_cast<std::size_t>(beam)].i, s.cat.fe.beams[static_cast<std::size_t>(beam)].j})
            if (const int k = sys.free_dof(node, 2); k >= 0) cw_z.push_back(k);
    std::sort(cw_z.begin(), cw_z.end());
    cw_z.erase(std::unique(cw_z.begin(), cw_z.end()), cw_z.end());
    for (std::size_t node = 0; node < s.cat.fe.nodes.size(); ++node)
        for (int c = 0; c < 3; ++c)
            if (const int k = sys.free_dof(static_cast<int>(node), c); k >= 0) translations.push_back(k);
    const double shares[] = {0.003, 0.01, 0.03, 0.1};
    int below[4] = {0, 0, 0, 0};
    for (int i = 0; i < b.count(); ++i) {
        double cw = 0.0, all = 0.0;
        for (int k : cw_z) cw = std::max(cw, std::abs(b.phit(i, k)));
        for (int k : translations) all = std::max(all, std::abs(b.phit(i, k)));
        for (int t = 0; t < 4; ++t)
            if (cw < shares[t] * all) ++below[t];
    }
    std::printf("%d DOFs, %d modes below 127 Hz, %zu contact-wire vertical DOFs; modes with max |phi_z| on the contact "
                "wire below r x max |phi| (translations):", sys.n, b.count(), cw_z.size());
    for (int t = 0; t < 4; ++t) std::printf(" r %.3g: %d (%.1f %%);", shares[t], below[t], 100.0 * below[t] / b.count());
    std::printf("\n");
}

// The cache: computed once and then read; a corrupted file (one byte of Φ flipped) or a truncated
// one is detected by its checksum or size, never used, and rebuilt.
TEST(ModalRun, CorruptedModeCacheIsRebuilt) {
    Small s;
    const fem::FeSystem sys = fem::assemble(s.cat.fe);
    const std::string dir = std::filesystem::temp_directory_path() / ("railcosim-modes-test-" + std::to_string(getpid()));
    std::filesystem::remove_all(dir);
    fem::ModalOptions o;
    o.cutoff_hz = 40.0;
    const fem::CachedModes first = fem::cached_modes(sys, o, dir);
    EXPECT_FALSE(first.from_cache);
    EXPECT_TRUE(first.rejected.empty()) << first.rejected;
    const fem::CachedModes again = fem::cached_modes(sys, o, dir);
    EXPECT_TRUE(again.from_cache);
    EXPECT_EQ(again.basis.phit, first.basis.phit);  // bit for bit
    EXPECT_EQ(again.basis.omega_rad_s, first.basis.omega_rad_s);
    {
        std::fstream f(first.path, std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(first.path) / 2));
        char c = 0;
        f.read(&c, 1);
        f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(first.path) / 2));
        c = static_cast<char>(c ^ 0x10);
        f.write(&c, 1);
    }
    const fem::CachedModes corrupted = fem::cached_modes(sys, o, dir);
    EXPECT_FALSE(corrupted.from_cache);
    EXPECT_NE(corrupted.rejected.find("checksum"), std::string::npos) << corrupted.rejected;
    EXPECT_EQ(corrupted.basis.phit, first.basis.phit);  // recomputed: the same modes
    EXPECT_TRUE(fem::cached_modes(sys, o, dir).from_cache);  // and rewritten
    std::filesystem::resize_file(first.path, std::filesystem::file_size(first.path) - 8);
    const fem::CachedModes truncated = fem::cached_modes(sys, o, dir);
    EXPECT_FALSE(truncated.from_cache);
    EXPECT_NE(truncated.rejected.find("size"), std::string::npos) << truncated.rejected;
    // A file whose magic is not format 2's (here the format-1 magic "RCSMODE1", whose reader is
    // gone) is rejected and rebuilt.
    {
        std::fstream f(first.path, std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(7);
        f.write("1", 1);
    }
    const fem::CachedModes bad_magic = fem::cached_modes(sys, o, dir);
    EXPECT_FALSE(bad_magic.from_cache);
    EXPECT_NE(bad_magic.rejected.find("not a mode cache file"), std::string::npos) << bad_magic.rejected;
    EXPECT_EQ(bad_magic.basis.phit, first.basis.phit);
    EXPECT_TRUE(fem::cached_modes(sys, o, dir).from_cache);  // rewritten
    // Another model (a changed tension) has another key: a file of its own.
    fem::FeSystem other = sys;
    other.K.coeffRef(0, 0) *= 1.0 + 1e-12;
    EXPECT_NE(fem::mode_cache_key(other, o), fem::mode_cache_key(sys, o));
    std::printf("mode cache %s: %d modes, rejected when corrupted (%s), truncated (%s), with another magic (%s)\n",
                first.path.c_str(), first.basis.count(), corrupted.rejected.c_str(), truncated.rejected.c_str(),
                bad_magic.rejected.c_str());
    std::filesystem::remove_all(dir);
}

namespace {
using modal_study::CaseFigures;

// An EN 50318 case of examples/en50318/ (modal_case_run.hpp: no frames, the default cut-off for
// cutoff_hz 0, the modes from the cached basis below basis_hz for a sweep).
CaseFigures run_en50318(const std::string& file, CatenarySolverKind solver, double cutoff_hz, double basis_hz = 0.0) {
    return modal_study::run_case("en50318/" + file, solver, cutoff_hz, basis_hz);
}

// Largest relative deviation of the statistics (mean, σ, Fm ± 3σ, max, min) and the uplift: the
// row of the EN 50318 tables, with the modal run's real-time factor (wall) last.
double compare(const char* label, const CaseFigures& d, const CaseFigures& m) {
    const std::array<double, 7> devs = modal_study::deviations(d.pantographs.at(0), m.pantographs.at(0));
    const double worst = modal_study::worst_of(devs);
    std::printf("| %s | %.1f | %d | %.1f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.2f | %.2f %% | %.3f |\n", label,
                m.modal.cutoff_hz, m.modal.modes, m.modal.seconds, devs[0] * 100, devs[1] * 100, devs[2] * 100,
                devs[3] * 100, devs[4] * 100, devs[5] * 100, devs[6] * 100, worst * 100, m.wall_s / m.simulated_s);
    return worst;
}

void study(const std::string& file, const char* label) {
    const CaseFigures d = run_en50318(file, CatenarySolverKind::Direct, 0.0);
    const post::ContactForceStatistics& ds = d.pantographs.at(0).stats;
    std::printf("direct: Fm %.3f N, sigma %.3f N, max %.3f N, min %.3f N, uplift %.2f mm, real-time factor %.3f\n",
                ds.mean_N, ds.std_N, ds.max_N, ds.min_N, d.pantographs.at(0).max_uplift_at_support_m * 1e3,
                d.wall_s / d.simulated_s);
    std::printf("| case | cut-off Hz | modes | modes s | dFm %% | dsigma %% | dFm+3s %% | dFm-3s %% | dmax %% | dmin %% | duplift %% | worst | RTF |\n");
    // RAILCOSIM_MODAL_STUDY="30 40 50": the cut-offs of the study; the default rule's (0) always.
    // RAILCOSIM_MODAL_STUDY_BASIS=127: the study's runs below 127 Hz take their modes from the
    // cached basis below 127 Hz (one Lanczos run for the sweep; the modes agree with their own
    // basis's to the Lanczos tolerance, not to the bit). The default's row too, when its
    // cut-off is below the basis's.
    std::vector<double> cutoffs = {0.0};
    double basis_hz = 0.0;
    if (const char* e = std::getenv("RAILCOSIM_MODAL_STUDY")) {
        std::istringstream in(e);
        for (double f; in >> f;) cutoffs.push_back(f);
    }
    if (const char* e = std::getenv("RAILCOSIM_MODAL_STUDY_BASIS")) basis_hz = std::atof(e);
    for (double f : cutoffs) {
        const double worst = compare(label, d, run_en50318(file, CatenarySolverKind::Modal, f, basis_hz));
        if (f == 0.0) {
            EXPECT_LT(worst, 0.01) << "the default cut-off keeps every statistic within 1 %";
        }
    }
}
}  // namespace

// Accuracy study (docs/modal-solver.md): EN 50318 at 300 and 250 km/h, the direct solver against
// the modal one at the default cut-off (and the cut-offs of RAILCOSIM_MODAL_STUDY), same mesh and
// step; every statistic of the 20 Hz filtered force in spans 5–6 and the largest support uplift.
//
// At the default cut-off (since 2026-12-25 the droppers' clamp frequency rules: 169 Hz, 5794
// modes; models::default_modal_cutoff_terms) both speeds are within 1 %: measured 2026-12-25
// ("mrule", these tests, an empty RAILCOSIM_MODE_CACHE, 300 km/h first so that 250 km/h reads its
// modes from the cache): 300 km/h worst Fm − 3σ 0.942 % (min 0.49 %, the rest ≤ 0.14 %; 109.2 s
// user CPU with the modes computed, peak 1.48 GB); 250 km/h worst Fmin 0.291 % (the rest ≤ 0.02 %;
// 63.3 s user CPU, modes from the cache).
// History: the former rule's 127 Hz (4609 modes) gave 300 km/h 0.930 %; at 250 km/h the Doppler
// rule's 94 Hz (3560 modes) left Fmin 2.17 % off and the floor's 110 Hz (4074 modes) 0.929 %
// (docs/modal-solver.md, "Default cut-off").
// The cut-off sweep of docs/modal-solver.md without a direct run and without a Lanczos run per
// cut-off: RAILCOSIM_MODAL_SWEEP="250:94 250:110 300:110" (speed in km/h : cut-off in Hz) runs the
// modal solver on examples/en50318/<speed>kmh.yaml at each cut-off with the modes taken from the
// cached basis below RAILCOSIM_MODAL_STUDY_BASIS Hz (models::RunControls::modal_basis_cutoff_hz)
// and prints the statistics to full precision; the deviations are taken against the direct runs'
// summary.json (railcosim run, the same app::assess). DISABLED: a study, not a check.
TEST(ModalLong, DISABLED_CutoffSweepFromOneBasis) {
    const char* sweep = std::getenv("RAILCOSIM_MODAL_SWEEP");
    const char* basis = std::getenv("RAILCOSIM_MODAL_STUDY_BASIS");
    if (!sweep || !basis) GTEST_SKIP() << "set RAILCOSIM_MODAL_SWEEP and RAILCOSIM_MODAL_STUDY_BASIS";
    std::istringstream in(sweep);
    for (std::string item; in >> item;) {
        const auto colon = item.find(':');
        ASSERT_NE(colon, std::string::npos) << item;
        const std::string file = item.substr(0, colon) + "kmh.yaml";
        const double cut = std::stod(item.substr(colon + 1));
        const CaseFigures r = run_en50318(file, CatenarySolverKind::Modal, cut, std::atof(basis));
        const post::ContactForceStatistics& ms = r.pantographs.at(0).stats;
        std::printf("sweep %s %.1f Hz: %d modes (highest %.3f Hz) mean %.9g std %.9g stat_max %.9g stat_min %.9g max %.9g "
                    "min %.9g uplift %.9g m; real-time factor %.3f\n",
                    file.c_str(), cut, r.modal.modes, r.modal.highest_hz, ms.mean_N, ms.std_N, ms.stat_max_N, ms.stat_min_N,
                    ms.max_N, ms.min_N, r.pantographs.at(0).max_uplift_at_support_m, r.wall_s / r.simulated_s);
        std::fflush(stdout);
    }
}

TEST(ModalLong, En50318At300KmhWithinOnePercentOfTheDirectSolver) { study("300kmh.yaml", "EN 50318 300"); }
TEST(ModalLong, En50318At250KmhWithinOnePercentOfTheDirectSolver) { study("250kmh.yaml", "EN 50318 250"); }

namespace {
// The EN 50318 300 km/h case with `extra` added to its simulation block, loaded from a temporary file.
Case load_with(const std::string& extra, std::string& path) {
    std::ifstream in(kEn50318 + "300kmh.yaml");
    std::stringstream text;
    text << in.rdbuf();
    std::string s = text.str();
    const std::string anchor = "  end_position: \"600 m\"";
    const auto at = s.find(anchor);
    EXPECT_NE(at, std::string::npos);
    s.insert(at + anchor.size(), std::string("\n") + extra);
    path = (std::filesystem::temp_directory_path() / ("railcosim-modal-case-" + std::to_string(getpid()) + ".yaml")).string();
    std::ofstream(path) << s;
    return io::load_case(path);
}
}  // namespace

// simulation.solver and simulation.modal_cutoff: read, written, and refused with file, line and key.
TEST(ModalRun, SolverKeysAreReadAndCheckedWithTheirLine) {
    std::string path;
    EXPECT_EQ(io::load_case(kEn50318 + "300kmh.yaml").simulation.solver, CatenarySolverKind::Direct);  // the default
    const Case c = load_with("  solver: modal\n  modal_cutoff: \"80 Hz\"", path);
    EXPECT_EQ(c.simulation.solver, CatenarySolverKind::Modal);
    EXPECT_DOUBLE_EQ(c.simulation.modal_cutoff, 80.0);
    auto message = [&](const std::string& extra) {
        try {
            load_with(extra, path);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    const std::string low = message("  solver: modal\n  modal_cutoff: \"10 Hz\"");
    EXPECT_NE(low.find("simulation.modal_cutoff"), std::string::npos) << low;
    EXPECT_NE(low.find("at least the 20 Hz filter"), std::string::npos) << low;
    EXPECT_NE(low.find(path), std::string::npos) << low;
    const std::string alone = message("  modal_cutoff: \"80 Hz\"");
    EXPECT_NE(alone.find("only allowed with solver: modal"), std::string::npos) << alone;
    const std::string bad = message("  solver: spectral");
    EXPECT_NE(bad.find("simulation.solver"), std::string::npos) << bad;
    std::printf("%s\n%s\n%s\n", low.c_str(), alone.c_str(), bad.c_str());
    std::filesystem::remove(path);
}

// The default rule (models::default_modal_cutoff_terms): ⌈max(f_filter · max(2 / (1 − V/c), 5.5),
// f_d,max)⌉, f_d,max the stiffest dropper's clamp frequency from the built catenary.
TEST(ModalRun, DefaultCutoffRule) {
    app::Prepared prep = app::prepare(kEn50318 + "300kmh.yaml");
    Case& c = prep.kase;
    // 2 × 20 Hz / (1 − V/c), c = sqrt(20 kN / 1.35 kg/m) = 121.7 m/s: 126.8 Hz; the floor 5.5 × 20 Hz
    // = 110 Hz; the droppers: k = 100 kN/m each (EN 50318), clamps 0.195 / 0.165 kg:
    // (1/2π) √(1e5 (1/0.195 + 1/0.165)) = 168.3 Hz, which rules at 250, 300 and 320 km/h: 169 Hz.
    models::ModalCutoffTerms t = models::default_modal_cutoff_terms(c, prep.catenary);
    std::printf("EN 50318 300 km/h: Doppler %.2f Hz, floor %.1f Hz, f_d %.2f - %.2f Hz (k %.1f - %.1f kN/m, %zu droppers) -> %.0f Hz\n",
                t.doppler_hz, t.floor_hz, t.dropper.f_min_hz, t.dropper.f_max_hz, t.dropper.k_min_N_per_m / 1e3,
                t.dropper.k_max_N_per_m / 1e3, t.dropper.droppers, t.cutoff_hz);
    const double f_d = std::sqrt(t.dropper.k_max_N_per_m * (1.0 / 0.195 + 1.0 / 0.165)) / (2.0 * M_PI);
    EXPECT_TRUE(t.dropper.defined);
    EXPECT_NEAR(t.dropper.k_max_N_per_m, 100e3, 1e-6);
    EXPECT_NEAR(t.dropper.f_max_hz, f_d, 1e-9);
    EXPECT_NEAR(t.dropper.f_max_hz, 168.3, 0.05);
    EXPECT_NEAR(t.doppler_hz, 126.8, 0.05);
    EXPECT_EQ(t.floor_hz, 110.0);
    EXPECT_EQ(t.cutoff_hz, 169.0);
    EXPECT_EQ(models::default_modal_cutoff_hz(c, prep.catenary), 169.0);
    c.simulation.speed = 250.0 / 3.6;  // Doppler 93.2 Hz, below the floor; the dropper term rules
    EXPECT_EQ(models::default_modal_cutoff_terms(c, prep.catenary).filter_term_hz, 110.0);
    EXPECT_EQ(models::default_modal_cutoff_hz(c, prep.catenary), 169.0);
    c.simulation.speed = 320.0 / 3.6;  // Doppler 2 × 20 / (1 − 88.9/121.7) = 148.3 Hz, still below f_d
    EXPECT_NEAR(models::default_modal_cutoff_terms(c, prep.catenary).doppler_hz, 148.3, 0.05);
    EXPECT_EQ(models::default_modal_cutoff_hz(c, prep.catenary), 169.0);
    c.simulation.speed = 350.0 / 3.6;  // Doppler 2 × 20 / (1 − 97.2/121.7) = 199.0 Hz: the filter term rules
    EXPECT_GT(models::default_modal_cutoff_terms(c, prep.catenary).doppler_hz, 169.0);
    EXPECT_EQ(models::default_modal_cutoff_hz(c, prep.catenary),
              std::ceil(models::default_modal_cutoff_terms(c, prep.catenary).doppler_hz));
    // Without lumped clamps the oscillator is not defined and the filter term alone is the rule.
    c.simulation.speed = 300.0 / 3.6;
    c.catenary.contact_wire.claw_mass = 0.0;
    EXPECT_FALSE(models::default_modal_cutoff_terms(c, prep.catenary).dropper.defined);
    EXPECT_EQ(models::default_modal_cutoff_hz(c, prep.catenary), 127.0);

    // The benchmark catenary: dropper EA 200 kN over 0.75–1.03 m, f_d 235.2–275.2 Hz: 276 Hz.
    const app::Prepared bench = app::prepare(std::string(RAILCOSIM_SOURCE_DIR) + "/examples/benchmark/benchmark-300kmh.yaml");
    t = models::default_modal_cutoff_terms(bench.kase, bench.catenary);
    std::printf("benchmark 300 km/h: Doppler %.2f Hz, floor %.1f Hz, f_d %.2f - %.2f Hz (k %.1f - %.1f kN/m, %zu droppers) -> %.0f Hz\n",
                t.doppler_hz, t.floor_hz, t.dropper.f_min_hz, t.dropper.f_max_hz, t.dropper.k_min_N_per_m / 1e3,
                t.dropper.k_max_N_per_m / 1e3, t.dropper.droppers, t.cutoff_hz);
    EXPECT_NEAR(t.dropper.f_min_hz, 235.2, 0.05);
    EXPECT_NEAR(t.dropper.f_max_hz, 275.2, 0.05);
    EXPECT_EQ(t.cutoff_hz, 276.0);
}

// On the small catenary the modal run converges to the direct one as the cut-off rises: the
// largest difference of the raw contact force falls with every doubling (printed: the figures).
TEST(ModalLong, ConvergesToTheDirectRunAsTheCutoffRises) {
    Small s;
    setenv("RAILCOSIM_MODE_CACHE", "", 1);
    const models::RunResult direct = models::run_pantograph_catenary(s.kase, *s.track, s.cat);
    s.kase.simulation.solver = CatenarySolverKind::Modal;
    double previous = 1e300;
    for (double f : {62.5, 125.0, 250.0, 500.0}) {
        s.kase.simulation.modal_cutoff = f;
        const models::RunResult modal = models::run_pantograph_catenary(s.kase, *s.track, s.cat);
        ASSERT_TRUE(modal.complete) << modal.stop_reason;
        const double diff = max_abs_difference(direct.pantographs[0].force_N, modal.pantographs[0].force_N);
        std::printf("cut-off %6.1f Hz: %4d modes, max |F_modal - F_direct| = %.4g N\n", f, modal.stats.modal.modes, diff);
        EXPECT_LT(diff, previous);
        previous = diff;
    }
}

// The `railcosim check` line (app::modal_summary): the Sturm count of the modes below the rule's
// cut-off, the same 5794 the Lanczos windows found below 169 Hz on EN 50318 300 km/h
// (docs/modal-solver.md, "Default cut-off"), and the rule's terms.
TEST(ModalRun, CheckLineCountsTheModes) {
    setenv("RAILCOSIM_MODE_CACHE", "", 1);
    app::Prepared prep = app::prepare(kEn50318 + "300kmh.yaml");
    prep.kase.simulation.solver = CatenarySolverKind::Modal;
    const std::string line = app::modal_summary(prep);
    std::printf("%s", line.c_str());
    EXPECT_NE(line.find("modal: 5794 modes below 169.0 Hz (default rule)"), std::string::npos) << line;
    EXPECT_NE(line.find("filter term 126.8 Hz (Doppler 126.8 Hz, floor 110.0 Hz)"), std::string::npos) << line;
    EXPECT_NE(line.find("f_d,max 168.3 Hz"), std::string::npos) << line;
    EXPECT_NE(line.find("-> 169 Hz"), std::string::npos) << line;
    EXPECT_NE(line.find("MB for the basis"), std::string::npos) << line;
}

// Two pantographs 40 m apart on the small catenary: with nearly all modes the modal run is the
// direct one for both (the watched DOFs of both contact windows are kept current): to 3e-4 N.
TEST(ModalRun, TwoPantographsWithNearlyAllModesGiveTheDirectRun) {
    Small s;
    setenv("RAILCOSIM_MODE_CACHE", "", 1);
    s.kase.pantographs.push_back(s.kase.pantographs[0]);
    s.kase.pantographs[1].name = "trailing";
    s.kase.pantographs[1].offset = 40.0;
    s.kase.simulation.start_position = 40.0;
    const models::RunResult direct = models::run_pantograph_catenary(s.kase, *s.track, s.cat);
    s.kase.simulation.solver = CatenarySolverKind::Modal;
    s.kase.simulation.modal_cutoff = 1000.0;
    const models::RunResult modal = models::run_pantograph_catenary(s.kase, *s.track, s.cat);
    ASSERT_TRUE(direct.complete) << direct.stop_reason;
    ASSERT_TRUE(modal.complete) << modal.stop_reason;
    for (std::size_t p = 0; p < 2; ++p) {
        const double diff = max_abs_difference(direct.pantographs[p].force_N, modal.pantographs[p].force_N);
        std::printf("pantograph %zu: max |F_modal - F_direct| = %.3g N over %zu samples\n", p, diff,
                    direct.pantographs[p].force_N.size());
        EXPECT_LT(diff, 3e-4);  // measured 1.75e-4 and 2.65e-4 N (2026-12-25)
    }
}

// The residual-flexibility correction (fem/modal_integrator.hpp): with it the static stiffness the
// pantograph meets is K's whatever the cut-off. At 5 m/s the run is quasi-static (droppers passed
// at 0.8 Hz), so the head follows the wire's static uplift: the modal run at a 20 Hz cut-off (a
// third of this model's modes) must give the direct run's head height. Without the correction the
// retained modes alone would miss part of the wire's point flexibility: printed as the share
// Σ φ_k²/ω² of K⁻¹[k,k] at a mid-span contact-wire DOF, and as the uplift error it would cause.
TEST(ModalRun, ResidualFlexibilityGivesTheStaticStiffness) {
    Small s;
    setenv("RAILCOSIM_MODE_CACHE", "", 1);
    s.kase.simulation.speed = 5.0;
    s.kase.simulation.start_position = 70.0;
    s.kase.simulation.end_position = 80.0;  // 2 s: mid-span of the middle span, over droppers
    const models::RunResult direct = models::run_pantograph_catenary(s.kase, *s.track, s.cat);
    s.kase.simulation.solver = CatenarySolverKind::Modal;
    s.kase.simulation.modal_cutoff = 20.0;
    const models::RunResult modal = models::run_pantograph_catenary(s.kase, *s.track, s.cat);
    ASSERT_TRUE(direct.complete) << direct.stop_reason;
    ASSERT_TRUE(modal.complete) << modal.stop_reason;
    const std::vector<double>& hd = direct.pantographs[0].head_height_m;
    const double h_range = *std::max_element(hd.begin(), hd.end()) - *std::min_element(hd.begin(), hd.end());
    const double dh = max_abs_difference(hd, modal.pantographs[0].head_height_m);
    // What the correction adds: the truncated modes' share of the point flexibility.
    const fem::FeSystem sys = fem::assemble(s.cat.fe);
    fem::ModalOptions o;
    o.cutoff_hz = 20.0;
    const fem::ModalBasis b = fem::compute_modes(sys, o);
    const fem::Beam& mid = s.cat.fe.beams[static_cast<std::size_t>(s.cat.contact_wires[0].beams[s.cat.contact_wires[0].beams.size() / 2])];
    const int k = sys.free_dof(mid.i, 2);
    ASSERT_GE(k, 0);
    fem::FactorisedSpd K(sys.K);
    Eigen::VectorXd e = Eigen::VectorXd::Zero(sys.n), x;
    e[k] = 1.0;
    K.solve(e, x);
    const double kept = (b.phit.col(k).array().square() / b.omega_rad_s.array().square()).sum();
    std::printf("%d modes below 20 Hz: at a mid-span contact-wire DOF the kept modes give %.4g m/N of K^-1 = %.4g m/N "
                "(%.1f %% missing without the correction; static uplift there %.2f mm); head height: max |modal - direct| = "
                "%.3g mm over a range of %.2f mm, max |dF| = %.3g N\n",
                b.count(), kept, x[k], 100.0 * (1.0 - kept / x[k]), 1e3 * x[k] * 120.0, dh * 1e3, h_range * 1e3,
                max_abs_difference(direct.pantographs[0].force_N, modal.pantographs[0].force_N));
    // Measured 2026-12-25: 233 modes, 1.5 % of the point flexibility above 20 Hz, i.e. 0.79 mm of
    // the 51 mm static uplift under 120 N that the modes alone would miss; the head height with
    // the correction is the direct run's to 0.0101 mm (range 14.0 mm), the force to 0.89 N (the
    // truncated modes' inertia at the droppers' passing).
    const double uncorrected_m = (1.0 - kept / x[k]) * x[k] * 120.0;
    EXPECT_GT(uncorrected_m, 0.5e-3);  // what the correction has to correct at this cut-off
    EXPECT_LT(dh, 0.02e-3);            // what is left with it: 40 times less
}

// With Rayleigh damping (the benchmark catenary's α = 0.0125 1/s, β = 1e-4 s on every element) the
// set-up's modal damping c_i = φᵢᵀ C_R φᵢ is computed (ModalStepper, 64 modes at a time) and its
// off-diagonal terms are dropped (the lumped masses and springs carry no Rayleigh damping). With
// nearly all modes the run must still be the direct one, to what those dropped terms and the
// truncated modes' damping (their residual part is static) make: 0.328 N over 1.25 s at 300 km/h
// (2026-12-25), against 2e-4 N without damping (NearlyAllModesGiveTheDirectRun). Which of the two
// causes it is was not separated.
TEST(ModalRun, RayleighDampedNearlyAllModesGiveTheDirectRun) {
    Small s;
    setenv("RAILCOSIM_MODE_CACHE", "", 1);
    s.kase.catenary.damping.global = {0.0125, 1e-4};
    s.kase.simulation.end_position = 100.0;
    s.cat = models::build_catenary(s.kase.catenary, *s.track);
    const models::RunResult direct = models::run_pantograph_catenary(s.kase, *s.track, s.cat);
    s.kase.simulation.solver = CatenarySolverKind::Modal;
    s.kase.simulation.modal_cutoff = 1000.0;
    const models::RunResult modal = models::run_pantograph_catenary(s.kase, *s.track, s.cat);
    ASSERT_TRUE(direct.complete) << direct.stop_reason;
    ASSERT_TRUE(modal.complete) << modal.stop_reason;
    const double diff = max_abs_difference(direct.pantographs[0].force_N, modal.pantographs[0].force_N);
    std::printf("Rayleigh alpha 0.0125 1/s, beta 1e-4 s: %d modes below %.0f Hz: max |F_modal - F_direct| = %.3g N over %zu samples\n",
                modal.stats.modal.modes, modal.stats.modal.cutoff_hz, diff, direct.pantographs[0].force_N.size());
    EXPECT_LT(diff, 0.4);
}

// Issue 19's accuracy study, hypothesis (a) (docs/modal-solver.md, "Why the benchmark catenary
// converges slowly"): the residual-flexibility correction acts at every load key, the contact's
// nodal loads (a DOF) and the droppers' slack compensations (a bar, along its g), so that the
// static stiffness at the contact wire, at a dropper clamp and along a dropper is K's. Checked
// through the stepper itself in its static limit: with Δt = 1e6 s every retained mode is
// quasi-static in one Newmark step (βΔt²ω² ≈ 7e12 for the lowest, 0.86 Hz; what is left scales
// as 1/Δt: the dampers' γΔt C against it), so the step's response to a unit load must be K⁻¹ b at
// every watched DOF (the clamp, 2 elements either side, a mid-span node) and in the dropper's
// elongation. Measured 2026-12-25: 6e-14 m/N of 4.3e-4 m/N (1.5e-10 relative), the elongation
// to 2e-16 m/N. The retained modes alone (40 Hz, Φ Ω⁻² Φᵀ b) miss 0.6 % of the wire's
// displacements but 73 % of the response to a dropper's compensation and 75 % of the dropper's
// own elongation (2.47e-6 of 9.72e-6 m/N): the droppers' stretching lives in high modes, which the
// correction supplies statically (printed).
TEST(ModalRun, ResidualFlexibilityIsExactAtTheClampTheWireAndAlongTheDroppers) {
    Small s;
    const fem::FeSystem sys = fem::assemble(s.cat.fe);
    const fem::SlackBars bars(s.cat.fe, sys);
    fem::ModalOptions o;
    o.cutoff_hz = 40.0;
    fem::ModalBasis basis = fem::compute_modes(sys, o);
    const fem::ModalBasis kept = basis;  // for the modes-alone figure
    fem::FactorisedSpd K(sys.K);
    Eigen::VectorXd d0;
    K.solve(sys.f_const, d0);  // f_s = K d0 − f_const = 0: the step's loads are the unit load alone
    fem::ModalStepper st(s.cat.fe, sys, bars, std::move(basis), 1e6, d0, 64);
    // The middle span's middle dropper: its contact-wire clamp, the clamp's neighbours along the
    // contact wire, and its bar.
    const std::size_t mid = s.cat.cw_dropper_nodes.size() / 2;
    const int clamp = s.cat.cw_dropper_nodes[mid];
    const std::vector<int>& cw = s.cat.contact_wires[0].beams;
    std::vector<int> nodes;
    for (std::size_t p = 0; p < cw.size(); ++p)
        if (s.cat.fe.beams[static_cast<std::size_t>(cw[p])].i == clamp) {
            ASSERT_GE(p, 2u);
            ASSERT_LT(p + 2, cw.size());
            for (std::size_t q = p - 2; q <= p + 2; ++q) nodes.push_back(s.cat.fe.beams[static_cast<std::size_t>(cw[q])].i);
            nodes.push_back(s.cat.fe.beams[static_cast<std::size_t>(cw[p + 2])].j);
        }
    ASSERT_EQ(nodes.size(), 6u);
    std::vector<int> watch;  // vertical DOFs: 2 elements before the clamp to 3 after, the mid-span node
    for (int nd : nodes) watch.push_back(sys.free_dof(nd, 2));
    const int mid_node = s.cat.fe.beams[static_cast<std::size_t>(cw[cw.size() / 2 + 3])].i;
    watch.push_back(sys.free_dof(mid_node, 2));
    std::size_t bar = bars.size();
    for (std::size_t b = 0; b < bars.size(); ++b)
        if (bars.model_index(b) == s.cat.dropper_bars[mid]) bar = b;
    ASSERT_LT(bar, bars.size());
    for (int k : watch) ASSERT_GE(k, 0);
    auto elongation_of = [&](std::size_t b, const Eigen::VectorXd& u) {
        double e = 0.0;
        for (int c = 0; c < 6; ++c)
            if (const int a = bars.dofs(b)[static_cast<std::size_t>(c)]; a >= 0) e += bars.direction(b)[c] * u[a];
        return e;
    };
    struct Load { const char* name; int key; };
    const Load loads[] = {{"clamp, vertical", watch[2]}, {"contact wire 2 elements from the clamp", watch[4]},
                          {"dropper compensation", sys.n + static_cast<int>(bar)}};
    std::printf("%d DOFs, %d modes below 40 Hz, the lowest %.3f Hz\n", sys.n, kept.count(), kept.omega_rad_s[0] / (2.0 * M_PI));
    long step = 0;
    for (const Load& L : loads) {
        Eigen::VectorXd b = Eigen::VectorXd::Zero(sys.n), x;
        if (L.key < sys.n) {
            b[L.key] = 1.0;
        } else {
            for (int c = 0; c < 6; ++c)
                if (const int a = bars.dofs(bar)[static_cast<std::size_t>(c)]; a >= 0) b[a] += bars.direction(bar)[c];
        }
        K.solve(b, x);
        const Eigen::VectorXd modes_alone =
            kept.phit.transpose() * ((kept.phit * b).array() / kept.omega_rad_s.array().square()).matrix();
        st.predict(0.0);
        const std::pair<int, double> unit[] = {{L.key, 1.0}};
        st.set_loads(unit, ++step);
        double worst = 0.0, scale = 0.0, missed = 0.0;
        for (int k : watch) {
            double d, v;
            st.trial_at(k, d, v);
            worst = std::max(worst, std::abs((d - d0[k]) - x[k]));
            scale = std::max(scale, std::abs(x[k]));
            missed = std::max(missed, std::abs(modes_alone[k] - x[k]));
        }
        const double e_direct = elongation_of(bar, x), e_modal = st.elongation(bar) - elongation_of(bar, d0);
        const double e_alone = elongation_of(bar, modes_alone);
        std::printf("unit load at the %s: K^-1 b up to %.4g m/N at the watched DOFs; stepper - K^-1 b: %.3g m/N "
                    "(the %d modes alone: %.3g m/N off, %.1f %%); the dropper's elongation %.4g m/N, stepper - direct %.3g "
                    "(the modes alone: %.4g m/N)\n",
                    L.name, scale, worst, kept.count(), missed, 100.0 * missed / scale, e_direct, e_modal - e_direct, e_alone);
        EXPECT_LT(worst, 1e-9 * scale) << L.name;
        EXPECT_LT(std::abs(e_modal - e_direct), 1e-9 * std::abs(e_direct) + 1e-15) << L.name;
        EXPECT_GT(missed, 1e-3 * scale) << L.name << ": the correction has something to correct";
    }
}
