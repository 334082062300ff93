// Modes of the linear structure K φ = ω² M φ (issue 19; docs/modal-solver.md): every mode below a
// cut-off frequency, by shift-invert Lanczos (Lanczos with the M inner product on (K − σM)⁻¹ M),
// in frequency windows: one unrestarted Lanczos run with full re-orthogonalisation per window
// (since 2026-12-25), Spectra's implicitly restarted SymGEigsShiftSolver for a window it does not
// finish (and for every window with ModalOptions::spectra_restarted, the method before).
//
// Windows: the number of eigenvalues below λ is the number of negative pivots of the LDLᵀ
// factorisation of K − λM (Sylvester's law of inertia, the Sturm count; Bathe, Finite Element
// Procedures, §11.4.3). The band [0, λ_cut] is cut into windows of about `window_modes` modes; in
// each, the shift σ is the window's centre, so the eigenvalues nearest σ are exactly those inside
// the window; Lanczos is asked for the count inside (from the Sturm counts) plus a margin, and the
// modes found inside must match the count — a missed mode is an error, never a silent gap.
//
// "Linear structure": K and M as assembled, i.e. every dropper taut and no contact. The modes are
// M-orthonormal (Φᵀ M Φ = I) and sorted by frequency; ModalBasis holds them as Φᵀ.
#pragma once

#include <Eigen/Dense>
#include <cstddef>

#include "fem/model.hpp"

namespace railcosim::fem {

struct ModalOptions {
    double cutoff_hz = 0.0;   // every mode with f < cutoff_hz
    // Target number of modes per shift-invert window. The re-orthogonalisation costs n·ncv per
    // Lanczos step, ncv ≈ 2× the window's modes (at least the modes + 40): the total grows with
    // this number above about 32 (BM_ModeWindows, EN 50318 modes below 20 Hz, 774 modes, CPU s:
    // 24 → 26.4, 32 → 25.3, 64 → 33.6; 160 took 268 s wall for 2362 modes below 60 Hz). Part of
    // the cache key: another window gives the same modes to the tolerance, not to the bit.
    int window_modes = 32;
    double tolerance = 1e-10; // Lanczos relative tolerance on the Ritz values of (K − σM)⁻¹M
    // Windows computed at once (each on its own thread with its own factorisation of K − σM).
    // 0: $RAILCOSIM_MODE_THREADS, else 1. Not part of the cache key: the basis is the same bit for
    // bit with any number (each window depends only on itself; tests/fem/test_modal.cpp).
    int threads = 0;
    // Every window by Spectra's implicitly restarted Lanczos, the method before 2026-12-25 (the
    // benchmark's "before"; modal.cpp). Part of the cache key.
    bool spectra_restarted = false;
    // Vectors per Lanczos block (1, 2, 3, 4, 6 or 8; modal.cpp, lanczos_window): each block is one
    // solve with the factor and one pass over the basis for all its vectors. Part of the cache key.
    // 1, the single-vector Lanczos: on EN 50318 below 20 Hz (774 modes, BM_ModeWindows/32/0/1/b,
    // load 11) block 4 took 4497 operator products and 15.0 s of CPU, block 1 2698 and 9.2 s: the
    // block Krylov space needs more vectors per converged mode than the cheaper passes save.
    int block_size = 1;
    // Re-orthogonalise every Lanczos vector against the whole basis (the default); false: only
    // when Simon's ω-recurrence estimates that the basis's loss of orthogonality exceeds ε^(3/4)
    // (partial re-orthogonalisation, single-vector Lanczos only; the blocks always re-orthogonalise
    // fully), with a Rayleigh–Ritz step per window (modal.cpp). Not the default: on EN 50318 at
    // 169 Hz it re-orthogonalised 42 % of the steps even at √ε and saved 4 % of the CPU time
    // (53.6 s against 55.6 s, docs/modal-solver.md "lanczos"). Part of the cache key.
    bool full_reorthogonalisation = true;
};

// The method's version, part of the mode cache's key: a change that moves the modes' last bits
// must change it, so that a run is the same whether its modes come from the cache or not.
// 1: Spectra's restarted Lanczos in every window; 2 (2026-12-25): one unrestarted Lanczos per window;
// 3 (2026-12-25, later): the Lanczos in blocks (ModalOptions::block_size), a mode whose residual
// fails refined by one residual-form inverse iteration (modal.cpp), the start vectors' seeds mixed.
// (ModalOptions::full_reorthogonalisation = false, partial re-orthogonalisation, 2026-12-25
// "lanczos", has its own key through that option; the default's modes are those of version 3.)
inline constexpr int kModesMethodVersion = 3;

struct ModalBasis {
    Eigen::VectorXd omega_rad_s;  // ascending
    // Φᵀ (m × n): row i is mode i (M-orthonormal), column k the modes at DOF k, contiguous: the
    // layout of the stepper's per-DOF rows (fem/modal_integrator.hpp), so that it is held once
    // (issue 19: the set-up held Φ and Φᵀ, 1.2 GB at 2470 modes on EN 50318).
    Eigen::MatrixXd phit;
    double cutoff_hz = 0.0;
    int windows = 0;
    long operations = 0;          // products with (K − σM)⁻¹ M over all windows
    double seconds = 0.0;         // wall time of compute_modes
    double sturm_seconds = 0.0;   // CPU time of the windows' plan (the Sturm-count factorisations)
    long sturm_factorisations = 0;
    int fallback_windows = 0;     // windows that needed Spectra's restarted Lanczos (modal.cpp)
    int residual_retries = 0;     // times a window's Ritz values had converged but not every mode's residual
    int refined_modes = 0;        // modes refined by a residual-form inverse iteration (modal.cpp)
    long reorthogonalisations = 0; // Lanczos steps re-orthogonalised against the whole basis (all of them when full)
    int threads = 1;
    int count() const { return static_cast<int>(omega_rad_s.size()); }
    double highest_hz() const;
    std::size_t bytes() const { return sizeof(double) * static_cast<std::size_t>(phit.size() + omega_rad_s.size()); }
};

// Number of eigenvalues ω² of (K, M) below lambda (rad²/s²): negative pivots of LDLᵀ(K − λM).
long eigenvalues_below(const FeSystem& sys, double lambda);

// Every mode below o.cutoff_hz. Throws NumericalError if a window does not converge or its modes
// do not match its Sturm count.
ModalBasis compute_modes(const FeSystem& sys, const ModalOptions& o);

struct ModalCheck {
    double orthonormality = 0.0;  // max |Φᵀ M Φ − I|
    double residual = 0.0;        // max over modes of ‖K φ − ω² M φ‖ / ‖K φ‖
};
ModalCheck check_modes(const FeSystem& sys, const ModalBasis& b);

}  // namespace railcosim::fem
