// Modes of the linear catenary (fem/modal.hpp, issue 19): the windowed shift-invert Lanczos
// against a dense generalised eigensolver on a small catenary, and its M-orthonormality,
// residuals, Sturm counts and time on the EN 50318 catenary (examples/en50318/300kmh.yaml).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <numbers>
#include <string>

#include "app/pipeline.hpp"
#include "fem/modal.hpp"
#include "geometry/track_factory.hpp"
#include "io/case_loader.hpp"

using namespace railcosim;

namespace {
const std::string kEn50318 = std::string(RAILCOSIM_SOURCE_DIR) + "/examples/en50318/300kmh.yaml";

// A small catenary: 2 spans of the EN 50318 one, 4 elements between droppers (a few hundred DOFs,
// small enough for a dense eigensolver).
models::CatenaryModel small_catenary(Case& kase) {
    kase = io::load_case(kEn50318);
    kase.catenary.spans = 2;
    kase.catenary.mesh.elements_between_droppers = 4;
    const auto track = geometry::make_track(kase.track);
    return models::build_catenary(kase.catenary, *track);
}
}  // namespace

// Every frequency below the cut-off equals the dense solver's (Eigen's
// GeneralizedSelfAdjointEigenSolver on the full K, M) to 1e-8 relative, with none missing.
TEST(Modal, WindowedLanczosMatchesADenseEigensolver) {
    Case kase;
    const models::CatenaryModel cat = small_catenary(kase);
    const fem::FeSystem sys = fem::assemble(cat.fe);
    const Eigen::MatrixXd K = sys.K, M = sys.M;
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> dense(K, M, Eigen::EigenvaluesOnly);
    ASSERT_EQ(dense.info(), Eigen::Success);
    fem::ModalOptions o;
    o.cutoff_hz = 60.0;
    o.window_modes = 16;  // several windows on this small model
    const fem::ModalBasis b = fem::compute_modes(sys, o);
    const double lambda_cut = std::pow(2.0 * std::numbers::pi * o.cutoff_hz, 2);
    long expected = 0;
    for (Eigen::Index i = 0; i < dense.eigenvalues().size(); ++i) expected += dense.eigenvalues()[i] < lambda_cut;
    ASSERT_EQ(b.count(), expected);
    EXPECT_EQ(fem::eigenvalues_below(sys, lambda_cut), expected);
    double worst = 0.0;
    for (int i = 0; i < b.count(); ++i) {
        const double w_dense = std::sqrt(dense.eigenvalues()[i]);
        worst = std::max(worst, std::abs(b.omega_rad_s[i] - w_dense) / w_dense);
    }
    const fem::ModalCheck c = fem::check_modes(sys, b);
    std::printf("%d DOFs, %d modes below %.0f Hz in %d windows; max relative frequency difference to the dense "
                "solver %.2e; |PhiT M Phi - I| %.2e; residual %.2e\n",
                sys.n, b.count(), o.cutoff_hz, b.windows, worst, c.orthonormality, c.residual);
    EXPECT_GT(b.windows, 2);
    EXPECT_EQ(b.fallback_windows, 0);  // every window by the unrestarted Lanczos, none by Spectra's
    EXPECT_LT(worst, 1e-8);
    // Measured 2026-12-25 (unrestarted Lanczos with Ericsson & Ruhe's correction): 2.1e-11 and
    // 4.1e-10 (Spectra's restarted Lanczos gave 1.6e-12 and 2.4e-11; without the correction the
    // residual was 1.5e-7).
    EXPECT_LT(c.orthonormality, 1e-10);
    EXPECT_LT(c.residual, 2e-9);
}

// The windows are independent (each its own factorisation and start vector): two threads give the
// one-thread basis bit for bit, and the modes of Spectra's restarted Lanczos (the method before
// 2026-12-25) to the tolerance: frequencies and, mode by mode, |φᵀ M φ_Spectra| = 1.
TEST(Modal, TwoThreadsGiveTheSameModesBitForBitAndSpectrasModesToTheTolerance) {
    Case kase;
    const models::CatenaryModel cat = small_catenary(kase);
    const fem::FeSystem sys = fem::assemble(cat.fe);
    fem::ModalOptions o;
    o.cutoff_hz = 60.0;
    o.window_modes = 16;
    o.threads = 1;
    const fem::ModalBasis one = fem::compute_modes(sys, o);
    o.threads = 2;
    const fem::ModalBasis two = fem::compute_modes(sys, o);
    o.threads = 1;
    o.block_size = 4;  // the block Lanczos (4 vectors per block)
    const fem::ModalBasis blocked = fem::compute_modes(sys, o);
    o.block_size = fem::ModalOptions{}.block_size;
    o.spectra_restarted = true;
    const fem::ModalBasis spectra = fem::compute_modes(sys, o);
    ASSERT_EQ(two.count(), one.count());
    ASSERT_EQ(spectra.count(), one.count());
    ASSERT_EQ(blocked.count(), one.count());
    EXPECT_EQ(two.threads, 2);
    EXPECT_EQ(std::memcmp(one.phit.data(), two.phit.data(), sizeof(double) * static_cast<std::size_t>(one.phit.size())), 0);
    EXPECT_EQ(std::memcmp(one.omega_rad_s.data(), two.omega_rad_s.data(), sizeof(double) * static_cast<std::size_t>(one.count())), 0);
    double dw = 0.0, dphi = 0.0, dw1 = 0.0, dphi1 = 0.0;
    for (int i = 0; i < one.count(); ++i) {
        dw = std::max(dw, std::abs(one.omega_rad_s[i] - spectra.omega_rad_s[i]) / spectra.omega_rad_s[i]);
        dw1 = std::max(dw1, std::abs(one.omega_rad_s[i] - blocked.omega_rad_s[i]) / blocked.omega_rad_s[i]);
        const Eigen::VectorXd a = one.phit.row(i).transpose(), b = spectra.phit.row(i).transpose(), c = blocked.phit.row(i).transpose();
        dphi = std::max(dphi, 1.0 - std::abs(a.dot(sys.M * b)));
        dphi1 = std::max(dphi1, 1.0 - std::abs(a.dot(sys.M * c)));
    }
    std::printf("%d modes in %d windows, block %d: 1 and 2 threads bit-identical; against Spectra's restarted Lanczos: max "
                "relative frequency difference %.2e, max 1 - |phi^T M phi_Spectra| %.2e; against the block-4 "
                "Lanczos %.2e, %.2e; operator products %ld (block 4 %ld, Spectra %ld)\n", one.count(), one.windows,
                fem::ModalOptions{}.block_size, dw, dphi, dw1, dphi1, one.operations, blocked.operations, spectra.operations);
    EXPECT_LT(dw, 1e-10);
    EXPECT_LT(dphi, 1e-8);
    EXPECT_LT(dw1, 1e-10);
    EXPECT_LT(dphi1, 1e-8);
}

// Partial re-orthogonalisation (the option ModalOptions::full_reorthogonalisation = false, 2026-12-25
// "lanczos": a Lanczos vector is re-orthogonalised only when Simon's ω-recurrence estimates a loss
// of orthogonality above ε^(3/4)) against the full one (the default) on the small catenary: the same
// frequencies and mode shapes to the tolerance, M-orthonormal as tightly (the windows' Rayleigh–Ritz
// step), the residual bound of the dense test above, and fewer steps re-orthogonalised than taken
// (all of them with the full one). Measured 2026-12-25: 987 of 1592 steps, 2.17e-12 in frequency,
// 1 − |φᵀMφ_full| 8.9e-16, |ΦᵀMΦ − I| 7.15e-13, residual 9.43e-10 (full 4.10e-10).
TEST(Modal, PartialReorthogonalisationGivesTheFullOnesModes) {
    Case kase;
    const models::CatenaryModel cat = small_catenary(kase);
    const fem::FeSystem sys = fem::assemble(cat.fe);
    fem::ModalOptions o;
    o.cutoff_hz = 60.0;
    o.window_modes = 16;
    o.full_reorthogonalisation = false;
    const fem::ModalBasis partial = fem::compute_modes(sys, o);
    o.full_reorthogonalisation = true;
    const fem::ModalBasis full = fem::compute_modes(sys, o);
    ASSERT_EQ(partial.count(), full.count());
    double dw = 0.0, dphi = 0.0;
    for (int i = 0; i < full.count(); ++i) {
        dw = std::max(dw, std::abs(partial.omega_rad_s[i] - full.omega_rad_s[i]) / full.omega_rad_s[i]);
        const Eigen::VectorXd a = partial.phit.row(i).transpose(), b = full.phit.row(i).transpose();
        dphi = std::max(dphi, 1.0 - std::abs(a.dot(sys.M * b)));
    }
    const fem::ModalCheck cp = fem::check_modes(sys, partial), cf = fem::check_modes(sys, full);
    std::printf("%d modes in %d windows: partial re-orthogonalisation %ld of %ld steps (full %ld of %ld); max relative "
                "frequency difference %.2e, max 1 - |phi^T M phi_full| %.2e; |PhiT M Phi - I| %.2e (full %.2e), "
                "residual %.2e (full %.2e)\n", full.count(), full.windows, partial.reorthogonalisations, partial.operations,
                full.reorthogonalisations, full.operations, dw, dphi, cp.orthonormality, cf.orthonormality, cp.residual,
                cf.residual);
    EXPECT_EQ(partial.fallback_windows, 0);
    EXPECT_LT(partial.reorthogonalisations, full.reorthogonalisations);
    EXPECT_LT(dw, 1e-10);
    EXPECT_LT(dphi, 1e-8);
    EXPECT_LT(cp.orthonormality, 1e-10);
    EXPECT_LT(cp.residual, 2e-9);
}

// The EN 50318 catenary at its default mesh: modes to 60 Hz, timed.
TEST(ModalLong, En50318CatenaryModesAreMOrthonormalWithSmallResiduals) {
    app::Prepared prep = app::prepare(kEn50318);
    const fem::FeSystem sys = fem::assemble(prep.catenary.fe);
    fem::ModalOptions o;
    o.cutoff_hz = 60.0;
    const fem::ModalBasis b = fem::compute_modes(sys, o);
    const fem::ModalCheck c = fem::check_modes(sys, b);
    std::printf("EN 50318: %d DOFs, %d modes below %.0f Hz (highest %.3f Hz) in %d windows, %ld operator "
                "products, %.2f s; |PhiT M Phi - I| %.2e; residual %.2e; %.1f MB\n",
                sys.n, b.count(), o.cutoff_hz, b.highest_hz(), b.windows, b.operations, b.seconds, c.orthonormality,
                c.residual, static_cast<double>(b.bytes()) / 1e6);
    EXPECT_EQ(fem::eigenvalues_below(sys, std::pow(2.0 * std::numbers::pi * o.cutoff_hz, 2)), b.count());
    EXPECT_LT(c.orthonormality, 1e-8);
    EXPECT_LT(c.residual, 1e-6);
}

// A measurement (DISABLED_: it asserts nothing): the EN 50318 test above with every window by
// Spectra's restarted Lanczos (the method before 2026-12-25), for its residual with 32-mode windows.
TEST(ModalLong, DISABLED_En50318ModesBySpectraRestarted) {
    app::Prepared prep = app::prepare(kEn50318);
    const fem::FeSystem sys = fem::assemble(prep.catenary.fe);
    fem::ModalOptions o;
    o.cutoff_hz = 60.0;
    o.spectra_restarted = true;
    const fem::ModalBasis b = fem::compute_modes(sys, o);
    const fem::ModalCheck c = fem::check_modes(sys, b);
    std::printf("EN 50318 by Spectra: %d modes in %d windows, %ld operator products, %.2f s; |PhiT M Phi - I| %.2e; "
                "residual %.2e\n", b.count(), b.windows, b.operations, b.seconds, c.orthonormality, c.residual);
}
