// The modal catenary solver against the direct one on EN 50318 300 km/h (examples/en50318/300kmh.yaml),
// in the same benchmark run (issue 19; docs/modal-solver.md, "performance"):
//   BM_DirectAndModal    one direct run and one modal run at the default cut-off (modes computed,
//                        not read from a cache: RAILCOSIM_MODE_CACHE is set empty, unless
//                        RAILCOSIM_BENCH_MODE_CACHE names a cache directory: then the modes are read
//                        from it, and the modal figures include the cache read), each timed by the
//                        run's own wall time and by the process's CPU time (std::clock, one thread:
//                        on a loaded machine the CPU figures and their ratio are the meaningful ones);
//                        the mode computation timed apart.
//   BM_ModeWindows/w/s/t/b the mode computation alone (fem::compute_modes) on the same model with w
//                        modes per shift-invert window, s = 1 for Spectra's restarted Lanczos (the
//                        method before 2026-12-25), t threads, b vectors per Lanczos block (the
//                        default 4; 1: the single-vector Lanczos), cut-off $RAILCOSIM_BENCH_MODE_CUTOFF Hz
//                        (default 30): the window size that costs least. CPU seconds as well as
//                        wall (the shared machine's load inflates the wall time).
// Counters: real-time factors, their ratio, modes, highest frequency, mode computation (s), peak
// memory (MB, ru_maxrss, process-wide: it includes the direct run's factor). Catenary frames are
// off (output.catenary_nodes: none) in both runs: with the modal solver a frame costs n·m.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <stdlib.h>
#include <string>

#include "app/pipeline.hpp"
#include "fem/modal.hpp"
#include "models/simulation.hpp"

namespace {

using namespace railcosim;

double peak_mb() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return static_cast<double>(ru.ru_maxrss) / 1024.0;
}

void BM_DirectAndModal(benchmark::State& state) {
    const char* bench_cache = std::getenv("RAILCOSIM_BENCH_MODE_CACHE");
    setenv("RAILCOSIM_MODE_CACHE", bench_cache ? bench_cache : "", 1);  // computed by default: their time is one of the figures
    for (auto _ : state) {
        app::Prepared prep = app::prepare(RAILCOSIM_SOURCE_DIR "/examples/en50318/300kmh.yaml");
        prep.kase.output.catenary_nodes = CatenaryNodes::None;
        const std::clock_t c0 = std::clock();
        const models::RunResult direct = models::run_pantograph_catenary(prep.kase, *prep.track, prep.catenary);
        const std::clock_t c1 = std::clock();
        const double peak_direct = peak_mb();
        prep.kase.simulation.solver = CatenarySolverKind::Modal;
        const models::RunResult modal = models::run_pantograph_catenary(prep.kase, *prep.track, prep.catenary);
        const std::clock_t c2 = std::clock();
        const double cpu_d = static_cast<double>(c1 - c0) / CLOCKS_PER_SEC;
        // The modal run's CPU time less the mode computation's CPU (every thread's, ModalInfo::compute_cpu_s;
        // 0 when the modes were read from the cache: then the cache read is in the modal figure).
        const models::ModalInfo& mi = modal.stats.modal;
        const double cpu_m_all = static_cast<double>(c2 - c1) / CLOCKS_PER_SEC;
        const double cpu_m = cpu_m_all - mi.compute_cpu_s;
        // The modal run's wall time includes the mode computation: the stepping alone is without it.
        const double modal_wall = modal.stats.wall_s - modal.stats.modal.seconds;
        const double rtf_d = direct.stats.wall_s / direct.stats.simulated_s, rtf_m = modal_wall / modal.stats.simulated_s;
        state.SetIterationTime(direct.stats.wall_s + modal.stats.wall_s);
        state.counters["rtf_direct"] = rtf_d;
        state.counters["rtf_modal"] = rtf_m;
        state.counters["ratio"] = rtf_d / rtf_m;
        state.counters["modes"] = modal.stats.modal.modes;
        state.counters["highest_hz"] = modal.stats.modal.highest_hz;
        state.counters["modes_s"] = modal.stats.modal.seconds;
        state.counters["peak_MB"] = peak_mb();
        state.counters["cpu_direct_s"] = cpu_d;
        state.counters["cpu_modal_s"] = cpu_m;
        state.counters["cpu_ratio"] = cpu_d / cpu_m;
        state.counters["cpu_rtf_modal"] = cpu_m / modal.stats.simulated_s;
        state.counters["cpu_rtf_direct"] = cpu_d / direct.stats.simulated_s;
        state.counters["modes_cpu_s"] = mi.compute_cpu_s;
        state.counters["obtain_cpu_s"] = mi.obtain_cpu_s;
        state.counters["setup_cpu_s"] = mi.setup_cpu_s;
        state.counters["peak_direct_MB"] = peak_direct;
        std::printf("\nEN 50318 300 km/h, %d DOFs, %.3f s simulated, %ld steps\n", direct.stats.dofs,
                    direct.stats.simulated_s, direct.stats.steps);
        std::printf("| solver | wall s | real-time factor | modes | highest Hz | modes s | peak MB |\n|---|---|---|---|---|---|---|\n");
        std::printf("| direct | %.2f | %.3f | | | | %.0f |\n", direct.stats.wall_s, rtf_d, peak_direct);
        std::printf("| modal (cut-off %.1f Hz) | %.2f (+ %.1f modes) | %.3f | %d | %.3f | %.1f | %.0f |\n",
                    modal.stats.modal.cutoff_hz, modal_wall, modal.stats.modal.seconds, rtf_m, modal.stats.modal.modes,
                    modal.stats.modal.highest_hz, modal.stats.modal.seconds, peak_mb());
        std::printf("ratio of real-time factors direct / modal: %.2f\n", rtf_d / rtf_m);
        std::printf("CPU: direct %.2f s (%.3f s per simulated s), modal %.2f s (%.3f; modes %s), ratio %.2f\n", cpu_d,
                    cpu_d / direct.stats.simulated_s, cpu_m, cpu_m / modal.stats.simulated_s,
                    mi.from_cache ? "from the cache" : "computed, their time taken off", cpu_d / cpu_m);
        // With the modes computed, the whole modal run's CPU (the computation included) against the direct run's.
        double load[3] = {0, 0, 0};
        getloadavg(load, 3);
        std::printf("modal run whole: %.2f s CPU (modes %s: %.2f s CPU, %.2f s wall; stepper set-up %.2f s CPU), "
                    "ratio to direct %.2f; peak %.0f MB after the direct run, %.0f MB after both; load average %.1f %.1f %.1f\n",
                    cpu_m_all, mi.from_cache ? "read" : "computed", mi.obtain_cpu_s, mi.obtain_wall_s, mi.setup_cpu_s,
                    cpu_d / cpu_m_all, peak_direct, peak_mb(), load[0], load[1], load[2]);
    }
}

void BM_ModeWindows(benchmark::State& state) {
    const char* e = std::getenv("RAILCOSIM_BENCH_MODE_CUTOFF");
    fem::ModalOptions o;
    o.cutoff_hz = e && *e ? std::atof(e) : 30.0;
    o.window_modes = static_cast<int>(state.range(0));
    o.spectra_restarted = state.range(1) != 0;
    o.threads = static_cast<int>(state.range(2));
    o.block_size = static_cast<int>(state.range(3));
    // RAILCOSIM_BENCH_PARTIAL_REORTH=1: partial re-orthogonalisation (ModalOptions::
    // full_reorthogonalisation = false, 2026-12-25 "lanczos"), against the default in the same binary.
    const char* partial = std::getenv("RAILCOSIM_BENCH_PARTIAL_REORTH");
    o.full_reorthogonalisation = !(partial && *partial == '1');
    const app::Prepared prep = app::prepare(RAILCOSIM_SOURCE_DIR "/examples/en50318/300kmh.yaml");
    const fem::FeSystem sys = fem::assemble(prep.catenary.fe);
    for (auto _ : state) {
        const std::clock_t c0 = std::clock();  // the process's CPU time: every thread's
        const fem::ModalBasis b = fem::compute_modes(sys, o);
        const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
        state.SetIterationTime(b.seconds);
        state.counters["modes"] = b.count();
        state.counters["windows"] = b.windows;
        state.counters["operations"] = static_cast<double>(b.operations);
        state.counters["cpu_s"] = cpu;
        state.counters["sturm_cpu_s"] = b.sturm_seconds;
        state.counters["fallbacks"] = b.fallback_windows;
        state.counters["residual_retries"] = b.residual_retries;
        state.counters["reorthogonalisations"] = static_cast<double>(b.reorthogonalisations);
        state.counters["peak_MB"] = peak_mb();
        if (const char* chk = std::getenv("RAILCOSIM_BENCH_MODE_CHECK"); chk && *chk == '1') {
            // |ΦᵀMΦ − I| and the worst residual (three dense n × m products: for the lower cut-offs)
            const fem::ModalCheck c = fem::check_modes(sys, b);
            state.counters["orthonormality"] = c.orthonormality;
            state.counters["residual"] = c.residual;
            std::printf("\ncheck: |PhiT M Phi - I| %.3e, max residual %.3e\n", c.orthonormality, c.residual);
        }
        double load[3] = {0, 0, 0};
        getloadavg(load, 3);
        std::printf("\nmodes below %.1f Hz, %d modes per window, %s, block %d, %d thread(s): %d modes (highest %.3f Hz) in %d "
                    "windows (%d by Spectra, %d residual retries, %d modes refined), %ld operations (%ld re-orthogonalised, %s), "
                    "%ld Sturm factorisations (%.1f s CPU), %.1f s wall, %.1f s CPU, peak %.0f MB, load average %.1f\n",
                    o.cutoff_hz, o.window_modes, o.spectra_restarted ? "Spectra restarted (before)" : "unrestarted Lanczos",
                    o.block_size, b.threads, b.count(), b.highest_hz(), b.windows, b.fallback_windows, b.residual_retries,
                    b.refined_modes, b.operations, b.reorthogonalisations, o.full_reorthogonalisation ? "full" : "partial",
                    b.sturm_factorisations, b.sturm_seconds, b.seconds, cpu, peak_mb(), load[0]);
    }
}

}  // namespace

// Args: modes per window, method (0 unrestarted Lanczos, 1 Spectra restarted: before 2026-12-25),
// threads, vectors per Lanczos block.
BENCHMARK(BM_ModeWindows)
    ->Args({32, 1, 1, 1})
    ->Args({32, 0, 1, 1})
    ->Args({48, 0, 1, 1})
    ->Args({64, 0, 1, 1})
    ->Args({32, 0, 1, 2})
    ->Args({32, 0, 1, 3})
    ->Args({32, 0, 1, 4})
    ->Args({32, 0, 1, 6})
    ->Args({48, 0, 1, 4})
    ->Args({64, 0, 1, 4})
    ->Args({32, 0, 2, 4})
    ->Args({32, 0, 2, 1})
    ->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
BENCHMARK(BM_DirectAndModal)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
