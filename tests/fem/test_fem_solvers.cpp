// Closed-form checks of the FE solvers (src/fem/solver.hpp, src/fem/nonlinear.hpp) on assembled
// FeModels: Newmark trapezoidal rule (thesis §5.3, Eq. 11.4–11.8), energy conservation, static
// sag and wave speed of a tensioned wire, and the tension-only bar (Eq. 5.10).
#include "fem/model.hpp"
#include "fem/nonlinear.hpp"
#include "fem/solver.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"

#include <cmath>
#include <numbers>
#include <vector>

using namespace railcosim::fem;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

const double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Single-DOF oscillator: one node, lumped mass m, spring k to ground along x; every other DOF
// fixed; no gravity.
struct Oscillator {
    FeModel model;
    FeSystem sys;
};

Oscillator make_oscillator(double m, double k, double c = 0.0) {
    Oscillator o;
    o.model.gravity_W = Vector3d::Zero();
    const int n = o.model.add_node(Vector3d(1.0, 2.0, 3.0));
    o.model.masses.push_back({n, m});
    SpringDamper s;
    s.i = n;
    s.stiffness[0] = k;
    s.damping[0] = c;
    o.model.springs.push_back(s);
    o.model.constraints.push_back({n, {false, true, true, true, true, true}});
    o.sys = assemble(o.model);
    return o;
}

// Integrates x0 = 1, v0 = 0 (consistent a0 = −k/m x0) up to t_end with n_steps steps; returns x.
double integrate_oscillator(const Oscillator& o, double k, double m, double t_end, int n_steps) {
    Newmark nm(o.sys, t_end / n_steps);
    FeState s, trial;
    s.resize(o.sys.n);
    trial.resize(o.sys.n);
    s.d[0] = 1.0;
    s.a[0] = -k / m * s.d[0];
    const VectorXd f_nl = VectorXd::Zero(o.sys.n);
    for (int i = 0; i < n_steps; ++i) {
        nm.predict(s);
        nm.solve(f_nl, trial);
        s = trial;
    }
    EXPECT_NEAR(s.t, t_end, 1e-12);
    return s.d[0];
}

}  // namespace

TEST(FemSolversNewmark, OscillatorIsOneFreeDof) {
    const Oscillator o = make_oscillator(2.0, 50.0);
    ASSERT_EQ(o.sys.n, 1);
    EXPECT_DOUBLE_EQ(MatrixXd(o.sys.M)(0, 0), 2.0);
    EXPECT_DOUBLE_EQ(MatrixXd(o.sys.K)(0, 0), 50.0);
}

// Observed order of accuracy of the trapezoidal rule: p = log2(e(h)/e(h/2)) → 2 (Newmark 1959;
// Hughes, The Finite Element Method, §9.1: β = 1/4, γ = 1/2 is second order).
TEST(FemSolversNewmark, SecondOrderConvergenceOfUndampedOscillator) {
    const double m = 2.0, omega = 5.0, k = m * omega * omega;  // ω t = 5 rad at t = 1: no extremum
    const Oscillator o = make_oscillator(m, k);
    const double exact = std::cos(omega * 1.0);  // x(t) = x0 cos ωt
    std::vector<double> err;
    for (int steps : {20, 40, 80, 160}) err.push_back(std::abs(integrate_oscillator(o, k, m, 1.0, steps) - exact));
    for (std::size_t i = 0; i + 1 < err.size(); ++i) {
        const double p = std::log2(err[i] / err[i + 1]);
        EXPECT_GT(p, 1.9) << "refinement " << i;
        EXPECT_LT(p, 2.1) << "refinement " << i;
    }
}

// The trapezoidal rule's amplification matrix has eigenvalues e^{±iθ}, θ = 2 atan(ωΔt/2)
// (Hughes §9.1.4), so with x0 = 1, v0 = 0 the discrete solution is exactly x_n = cos(n θ):
// no amplitude decay, period elongation T̄/T = ωΔt / θ ≈ 1 + (ωΔt)²/12.
TEST(FemSolversNewmark, TrapezoidalRulePeriodElongationIsExact) {
    const double m = 1.5, omega = 2.0 * kPi, k = m * omega * omega;
    const Oscillator o = make_oscillator(m, k);
    const double dt = 0.05;  // ωΔt = 0.314: elongation 0.82 %
    const int steps = 37;
    const double theta = 2.0 * std::atan(0.5 * omega * dt);
    const double x = integrate_oscillator(o, k, m, steps * dt, steps);
    EXPECT_NEAR(x, std::cos(steps * theta), 1e-12);
    // ... and it is not the exact solution: the elongation is visible at this step size.
    EXPECT_GT(std::abs(x - std::cos(omega * steps * dt)), 1e-2);
    EXPECT_NEAR(omega * dt / theta, 1.0 + std::pow(omega * dt, 2) / 12.0, 1e-4);
}

// Damped single DOF under a constant force: settles to F/k (static limit of Eq. 5.4).
TEST(FemSolversNewmark, DampedOscillatorSettlesToStaticDeflection) {
    const double m = 1.0, k = 400.0, c = 8.0;  // ζ = 0.2
    const Oscillator o = make_oscillator(m, k, c);
    Newmark nm(o.sys, 1e-3);
    FeState s, trial;
    s.resize(1);
    trial.resize(1);
    VectorXd f(1);
    f[0] = 12.0;
    s.a[0] = f[0] / m;  // consistent with d = v = 0
    for (int i = 0; i < 10000; ++i) {  // 10 s ≫ 1/(ζω) = 0.25 s
        nm.predict(s);
        nm.solve(f, trial);
        s = trial;
    }
    EXPECT_NEAR(s.d[0], f[0] / k, 1e-9);
    EXPECT_EQ(nm.solves(), 10000);
}

// ---------------------------------------------------------------------------------------------
// Tensioned wire along x, pinned at both ends (translations) and θx fixed at one end (otherwise
// a rigid twist about the axis is a mechanism). Contact-wire data (EN 50318 reference case):
// T = 20 kN, ρA = 1.35 kg/m, EI = 195 N·m², EA = 18 MN.
namespace {

struct Wire {
    FeModel model;
    std::vector<int> nodes;
};

constexpr double kT = 20000.0, kRho = 1.35, kEI = 195.0, kEA = 18.0e6;

Wire make_wire(double span, int elements, bool gravity) {
    Wire w;
    if (!gravity) w.model.gravity_W = Vector3d::Zero();
    BeamSection sec;
    sec.EA = kEA;
    sec.EIy = sec.EIz = kEI;
    sec.GJ = kEI;
    sec.mass_per_length = kRho;
    sec.polar_inertia_per_length = kRho * 150e-6 / (2.0 * kPi);
    for (int i = 0; i <= elements; ++i) w.nodes.push_back(w.model.add_node(Vector3d(span * i / elements, 0.0, 5.3)));
    for (int e = 0; e < elements; ++e) {
        Beam b;
        b.i = w.nodes[static_cast<std::size_t>(e)];
        b.j = w.nodes[static_cast<std::size_t>(e + 1)];
        b.section = sec;
        b.tension_N = kT;
        w.model.beams.push_back(b);
    }
    w.model.constraints.push_back({w.nodes.front(), {true, true, true, true, false, false}});
    w.model.constraints.push_back(Constraint::pinned(w.nodes.back()));
    return w;
}

}  // namespace

// Taut string under its weight w = ρA g: parabola with mid-span sag w L² / (8T) (Irvine, Cable
// Structures, §1.2). The bending correction is ~8EI/(T L²) = 2e-5 relative here.
TEST(FemSolversWire, StaticSagUnderSelfWeight) {
    const double L = 60.0;
    const Wire w = make_wire(L, 40, true);
    const FeSystem sys = assemble(w.model);
    const FactorisedSpd K(sys.K);
    const StaticResult st = solve_static(w.model, sys, K, VectorXd::Zero(sys.n));
    const double g = -w.model.gravity_W.z();
    const double sag_exact = kRho * g * L * L / (8.0 * kT);
    const double sag = -node_translation(sys, st.d, w.nodes[20]).z();
    EXPECT_NEAR(sag, sag_exact, 0.01 * sag_exact);
    // The whole shape is the parabola w x (L − x) / (2T).
    for (int i : {5, 10, 30}) {
        const double x = L * i / 40.0;
        const double exact = kRho * g * x * (L - x) / (2.0 * kT);
        EXPECT_NEAR(-node_translation(sys, st.d, w.nodes[static_cast<std::size_t>(i)]).z(), exact, 0.01 * exact) << i;
    }
    // Straight wire: the pre-stress cancels at inner nodes, nothing moves axially or laterally.
    EXPECT_NEAR(node_translation(sys, st.d, w.nodes[20]).x(), 0.0, 1e-12);
    EXPECT_NEAR(node_translation(sys, st.d, w.nodes[20]).y(), 0.0, 1e-12);
    // Support reactions carry the weight: each end ρA g L / 2 upwards.
    EXPECT_NEAR(support_reaction(sys, st.d, w.nodes.front()).z(), 0.5 * kRho * g * L, 1e-6 * kRho * g * L);
}

// Transverse wave speed C = sqrt(T/ρ) (EN 50119) from the natural frequencies of the pinned–
// pinned string, f_n = n C / (2L) (with the bending correction sqrt(1 + EI (nπ/L)²/T) ≈ 1 + 1e-4).
TEST(FemSolversWire, WaveSpeedFromNaturalFrequencies) {
    const double L = 20.0;
    const Wire w = make_wire(L, 30, false);
    const FeSystem sys = assemble(w.model);
    const MatrixXd K = MatrixXd(sys.K), M = MatrixXd(sys.M);
    Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> es(K, M);
    ASSERT_EQ(es.info(), Eigen::Success);
    const VectorXd& lam = es.eigenvalues();  // ascending; transverse modes come in (y, z) pairs
    const double c_exact = std::sqrt(kT / kRho);
    for (int n = 1; n <= 3; ++n) {
        for (int pair = 0; pair < 2; ++pair) {
            const double f = std::sqrt(lam[2 * (n - 1) + pair]) / (2.0 * kPi);
            const double c = 2.0 * L * f / n;
            EXPECT_NEAR(c, c_exact, 0.01 * c_exact) << "mode " << n;
            // Tighter: the tensioned Euler–Bernoulli beam, ω_n = (nπ/L) sqrt(T/ρ) sqrt(1 + EI (nπ/L)²/T)
            // (pinned–pinned, exact); the FE discretisation error of these modes is < 1e-5.
            const double kn = n * kPi / L;
            EXPECT_NEAR(c, c_exact * std::sqrt(1.0 + kEI * kn * kn / kT), 1e-4 * c_exact) << "mode " << n;
        }
    }
}

// Undamped linear system with constant load f: the trapezoidal rule conserves
// E = ½vᵀMv + ½dᵀKd − fᵀd exactly (Hughes §9.3; the discrete energy identity of β=1/4, γ=1/2).
// Start from the static shape under gravity + a mid-span point load, remove the point load.
// E is compared with the energy of the oscillation, ½ΔdᵀKΔd, Δd = d0 − d_static(gravity only),
// so that the large static part of E does not make the relative check trivial.
TEST(FemSolversWire, TrapezoidalRuleConservesEnergyOfReleasedWire) {
    const double L = 20.0;
    const Wire w = make_wire(L, 20, true);
    const FeSystem sys = assemble(w.model);
    const FactorisedSpd K(sys.K);
    VectorXd P = VectorXd::Zero(sys.n);
    P[sys.free_dof(w.nodes[7], 2)] = -200.0;  // 200 N down, off-centre to excite even modes too
    VectorXd d0, d_static;
    K.solve(VectorXd(sys.f_const + P), d0);
    K.solve(sys.f_const, d_static);
    const VectorXd& f = sys.f_const;
    auto energy = [&](const FeState& s) {
        return 0.5 * s.v.dot(sys.M * s.v) + 0.5 * s.d.dot(sys.K * s.d) - f.dot(s.d);
    };
    const VectorXd dd = d0 - d_static;
    const double e_osc = 0.5 * dd.dot(sys.K * dd);
    ASSERT_GT(e_osc, 0.0);

    FeState s, trial;
    s.resize(sys.n);
    trial.resize(sys.n);
    s.d = d0;
    const FactorisedSpd Mf(sys.M);
    Mf.solve(VectorXd(f - sys.K * d0), s.a);  // consistent initial acceleration (= M⁻¹(−P))
    const double e0 = energy(s);
    const double dt = 1e-3;
    Newmark nm(sys, dt);
    const VectorXd zero = VectorXd::Zero(sys.n);
    double max_dev = 0.0, max_kinetic = 0.0;
    for (int i = 0; i < 2000; ++i) {  // 2 s
        nm.predict(s);
        nm.solve(zero, trial);
        s = trial;
        max_dev = std::max(max_dev, std::abs(energy(s) - e0));
        max_kinetic = std::max(max_kinetic, 0.5 * s.v.dot(sys.M * s.v));
    }
    EXPECT_LT(max_dev, 1e-6 * e_osc);
    // The wire really oscillates: most of the oscillation energy passes through kinetic energy.
    EXPECT_GT(max_kinetic, 0.5 * e_osc);
}

// ---------------------------------------------------------------------------------------------
// Tension-only bar (dropper), Eq. 5.10: node B above the clamped node A, joined by a tension-only
// bar of stiffness k and held by a spring k_s to ground along z; a downward load P on B pushes
// the bar into compression. Closed form: a bar with residual compressive stiffness r·k gives
// u = −P/(k_s + r k) and bar force N = r k u.
namespace {

struct BarModel {
    FeModel model;
    int b = -1;
};

BarModel make_bar_model(bool with_bar, double k, double ks, double ratio, double n0 = 0.0) {
    BarModel m;
    m.model.gravity_W = Vector3d::Zero();
    const int a = m.model.add_node(Vector3d(0.0, 0.0, 0.0));
    m.b = m.model.add_node(Vector3d(0.0, 0.0, 1.0));
    if (with_bar) {
        Bar bar;
        bar.i = a;
        bar.j = m.b;
        bar.k_axial_N_per_m = k;
        bar.tension_N = n0;
        bar.tension_only = true;
        bar.compression_stiffness_ratio = ratio;
        m.model.bars.push_back(bar);
    }
    SpringDamper s;
    s.i = m.b;
    s.stiffness = {ks, ks, ks, 0.0, 0.0, 0.0};
    m.model.springs.push_back(s);
    m.model.constraints.push_back(Constraint::clamped(a));
    return m;
}

double uz_of(const FeSystem& sys, const VectorXd& d, int node) { return node_translation(sys, d, node).z(); }

}  // namespace

TEST(FemSolversSlackBar, CompressedTensionOnlyBarCarriesNoForce) {
    const double k = 1.0e5, ks = 1.0e5, P = 100.0;
    const BarModel with = make_bar_model(true, k, ks, 0.0);
    const BarModel without = make_bar_model(false, k, ks, 0.0);
    const FeSystem sw = assemble(with.model), so = assemble(without.model);
    ASSERT_EQ(sw.n, 3);
    ASSERT_EQ(so.n, 3);
    const FactorisedSpd Kw(sw.K), Ko(so.K);
    VectorXd fw = VectorXd::Zero(3), fo = VectorXd::Zero(3);
    fw[sw.free_dof(with.b, 2)] = -P;
    fo[so.free_dof(without.b, 2)] = -P;
    const StaticResult rw = solve_static(with.model, sw, Kw, fw);
    const StaticResult ro = solve_static(without.model, so, Ko, fo);
    EXPECT_EQ(rw.slack_bars, 1);
    EXPECT_GT(rw.iterations, 1);
    const SlackBars slack(with.model, sw);
    ASSERT_EQ(slack.size(), 1u);
    EXPECT_EQ(slack.model_index(0), 0);
    EXPECT_EQ(slack.force(0, rw.d), 0.0);
    EXPECT_NEAR(uz_of(sw, rw.d, with.b), -P / ks, 1e-9);  // closed form, r = 0
    EXPECT_NEAR(uz_of(sw, rw.d, with.b), uz_of(so, ro.d, without.b), 1e-9);
    // The compensation at the converged state is exactly the compressive part k·(g·u) on B.
    VectorXd comp = VectorXd::Zero(3);
    EXPECT_EQ(slack.add_compensation(rw.d, comp), 1);
    EXPECT_NEAR(comp[sw.free_dof(with.b, 2)], k * uz_of(sw, rw.d, with.b), 1e-6);
}

TEST(FemSolversSlackBar, ResidualCompressionStiffnessGivesRatioTimesForce) {
    const double k = 1.0e5, ks = 5.0e4, P = 100.0, r = 0.1;
    const BarModel m = make_bar_model(true, k, ks, r);
    const FeSystem sys = assemble(m.model);
    const FactorisedSpd K(sys.K);
    VectorXd f = VectorXd::Zero(sys.n);
    f[sys.free_dof(m.b, 2)] = -P;
    const StaticResult res = solve_static(m.model, sys, K, f);
    const double u_exact = -P / (ks + r * k);
    const double u = uz_of(sys, res.d, m.b);
    EXPECT_NEAR(u, u_exact, 1e-9);
    const SlackBars slack(m.model, sys);
    const double N_linear = k * u;  // elongation g·u = u_z(B) (g = [−e; e], e = +z)
    EXPECT_NEAR(slack.force(0, res.d), r * N_linear, 1e-6);
    EXPECT_NEAR(slack.force(0, res.d), r * k * u_exact, 1e-4);
}

TEST(FemSolversSlackBar, BarInTensionActsAsLinearSpring) {
    // Pull B up: the bar stays in tension; u = P/(k_s + k), N = N0 + k u; no compensation.
    const double k = 1.0e5, ks = 5.0e4, P = 100.0, n0 = 30.0;
    const BarModel m = make_bar_model(true, k, ks, 0.0, n0);
    const FeSystem sys = assemble(m.model);
    const FactorisedSpd K(sys.K);
    VectorXd f = VectorXd::Zero(sys.n);
    f[sys.free_dof(m.b, 2)] = P;
    const StaticResult res = solve_static(m.model, sys, K, f);
    EXPECT_EQ(res.slack_bars, 0);
    EXPECT_EQ(res.iterations, 1);
    // The pre-stress N0 enters f^t = −g N0 (model.hpp): the bar pulls B down by N0.
    const double u_exact = (P - n0) / (ks + k);
    EXPECT_NEAR(uz_of(sys, res.d, m.b), u_exact, 1e-12);
    const SlackBars slack(m.model, sys);
    EXPECT_NEAR(slack.force(0, res.d), n0 + k * u_exact, 1e-9);
}

// The slack iteration of solve_static is a fixed point u ← K⁻¹(f + (1−r) k g gᵀ u) with the
// bar's full stiffness left in K; it contracts by (1−r)k / (k + k_s) per iteration. For a dropper
// much stiffer than what holds its node (k = 100 kN/m on a support of 10 kN/m — the order of a
// contact wire's local stiffness between droppers, ~2T/a = 2·20 kN / 6 m), that is 0.91 and 50
// iterations reach only ~1e-2 of the initial error: solve_static throws NumericalError although the
// problem is well posed (closed form u = −P/k_s). Disabled: documents a src/fem/nonlinear.cpp
// limitation reported to the lead.
TEST(FemSolversSlackBar, StiffSlackBarOnSoftSupportConverges) {
    const double k = 1.0e5, ks = 1.0e4, P = 100.0;
    const BarModel m = make_bar_model(true, k, ks, 0.0);
    const FeSystem sys = assemble(m.model);
    const FactorisedSpd K(sys.K);
    VectorXd f = VectorXd::Zero(sys.n);
    f[sys.free_dof(m.b, 2)] = -P;
    StaticResult res;
    ASSERT_NO_THROW(res = solve_static(m.model, sys, K, f));
    EXPECT_NEAR(uz_of(sys, res.d, m.b), -P / ks, 1e-9);
}

// The factorisation refuses symmetric matrices that are not positive definite (LDLᵀ would accept
// them with negative pivots): a singular and an indefinite 2×2.
TEST(FemSolversFactorisation, RefusesIndefiniteAndSingularMatrices) {
    auto make = [](double a, double b, double c) {
        railcosim::fem::SparseMatrix A(2, 2);
        A.insert(0, 0) = a;
        A.insert(1, 0) = b;
        A.insert(0, 1) = b;
        A.insert(1, 1) = c;
        A.makeCompressed();
        return A;
    };
    EXPECT_NO_THROW(railcosim::fem::FactorisedSpd(make(2.0, 0.5, 1.0)));
    EXPECT_THROW(railcosim::fem::FactorisedSpd(make(2.0, 0.5, -1.0)), railcosim::NumericalError);
    EXPECT_THROW(railcosim::fem::FactorisedSpd(make(2.0, 0.5, 0.125)), railcosim::NumericalError);  // det = 0
}

// refactorise() with the pattern unchanged reuses the analysis and must give the factor a new
// FactorisedSpd would, to the bit; with another pattern it analyses afresh; after a refused matrix
// it still works. The matrices: K of a tensioned wire at two tensions (same pattern), and the same
// wire with one extra coupling entry (new pattern).
TEST(FemSolversFactorisation, RefactoriseEqualsAFreshFactorisation) {
    const Wire w = make_wire(60.0, 40, true);
    const FeSystem sys = assemble(w.model);
    const SparseMatrix K1 = sys.K;
    SparseMatrix K2 = sys.K;
    for (int k = 0; k < K2.outerSize(); ++k)
        for (SparseMatrix::InnerIterator it(K2, k); it; ++it) it.valueRef() *= 1.0 + 1e-3 * ((it.row() + k) % 5);
    SparseMatrix K3 = sys.K;  // one more off-diagonal pair: another pattern
    const int a = 1, b = sys.n - 2;
    K3.coeffRef(a, b) += 1e-3;
    K3.coeffRef(b, a) += 1e-3;
    K3.makeCompressed();
    const VectorXd rhs = VectorXd::LinSpaced(sys.n, -1.0, 2.0);
    auto solved = [&](const FactorisedSpd& F) { VectorXd x; F.solve(rhs, x); return x; };

    FactorisedSpd F(K1);
    F.refactorise(K2);
    EXPECT_EQ(F.analyses(), 1);  // the same pattern: the analysis is reused
    const VectorXd x2 = solved(F), x2_fresh = solved(FactorisedSpd(K2));
    for (int i = 0; i < sys.n; ++i) ASSERT_EQ(x2[i], x2_fresh[i]) << i;
    F.refactorise(K3);
    EXPECT_EQ(F.analyses(), 2);  // a new pattern: analysed afresh
    const VectorXd x3 = solved(F);
    EXPECT_LT((K3 * x3 - rhs).norm(), 1e-10 * rhs.norm());
    const VectorXd x3_fresh = solved(FactorisedSpd(K3));
    for (int i = 0; i < sys.n; ++i) ASSERT_EQ(x3[i], x3_fresh[i]) << i;

    SparseMatrix bad = K1;
    bad.coeffRef(0, 0) = -1.0;
    EXPECT_THROW(F.refactorise(bad), railcosim::NumericalError);
    EXPECT_EQ(F.analyses(), 3);  // K1's pattern, not K3's: analysed, then refused
    F.refactorise(K1);
    EXPECT_EQ(F.analyses(), 4);  // the same pattern, but nothing is kept after a refusal
    const VectorXd x1 = solved(F), x1_fresh = solved(FactorisedSpd(K1));
    for (int i = 0; i < sys.n; ++i) ASSERT_EQ(x1[i], x1_fresh[i]) << i;
}

// HHT-α (Hughes, The Finite Element Method, §9.3.3): second order on a slow oscillator, and it
// damps a mode that the time step does not resolve (ωΔt = 10) while the trapezoidal rule keeps
// its amplitude (spectral radius 1). Both run on the same structure.
namespace {
double run_hht(const Oscillator& o, double k, double m, double dt, int steps, double alpha) {
    Newmark nm = Newmark::hht(o.sys, dt, alpha);
    FeState s, trial;
    s.resize(o.sys.n);
    trial.resize(o.sys.n);
    s.d[0] = 1.0;
    s.a[0] = -k / m;
    const VectorXd zero = VectorXd::Zero(o.sys.n);
    for (int i = 0; i < steps; ++i) {
        nm.predict(s, &zero);
        nm.solve(zero, trial);
        s = trial;
    }
    return s.d[0];
}
}  // namespace

TEST(FemSolversHht, SecondOrderAndHighFrequencyDissipation) {
    const double m = 1.0, k = 4.0 * kPi * kPi;  // 1 Hz
    const Oscillator o = make_oscillator(m, k);
    std::vector<double> err;
    // At t = 1.25 s the exact displacement cos(2π·1.25) is 0, so the error measures the phase
    // (second order); at whole periods the phase error would only enter squared.
    for (int steps : {40, 80, 160, 320})
        err.push_back(std::abs(run_hht(o, k, m, 1.0 / steps, steps * 5 / 4, -0.1) - std::cos(2.0 * kPi * 1.25)));
    for (std::size_t i = 0; i + 1 < err.size(); ++i) {
        const double order = std::log2(err[i] / err[i + 1]);
        EXPECT_GT(order, 1.8) << i;
        EXPECT_LT(order, 2.2) << i;
    }
    // ωΔt = 10: after 50 steps HHT (α = −0.1) has damped the mode, the trapezoidal rule has not.
    const double dt = 10.0 / (2.0 * kPi);
    EXPECT_LT(std::abs(run_hht(o, k, m, dt, 50, -0.1)), 0.2);
    EXPECT_GT(std::abs(run_hht(o, k, m, dt, 50, 0.0)) + std::abs(run_hht(o, k, m, dt, 51, 0.0)), 0.5);
}

// A spring-damper with its own axes (SpringDamper::R_WS, used for the absorbing wire ends on
// curved track): the translational blocks are R diag(k) Rᵀ (and the same for c), to ground and
// between two nodes, symmetric, and identical to the world-axes form when R = I.
TEST(FemSpringDamper, RotatedAxesGiveRDiagRTBlocks) {
    const double a = 0.7, b = -0.3;
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(a, Vector3d::UnitZ()) * Eigen::AngleAxisd(b, Vector3d::UnitX())).matrix();
    const Vector3d k(1e3, 2e4, 5e5), c(3.0, 40.0, 0.0);
    const Eigen::Matrix3d K_expected = R * k.asDiagonal() * R.transpose();
    const Eigen::Matrix3d C_expected = R * c.asDiagonal() * R.transpose();
    auto block = [](const SparseMatrix& A, const FeSystem& sys, int ni, int nj) {
        const MatrixXd D(A);
        Eigen::Matrix3d out;
        for (int r = 0; r < 3; ++r)
            for (int q = 0; q < 3; ++q) out(r, q) = D(sys.free_dof(ni, r), sys.free_dof(nj, q));
        return out;
    };
    {  // to ground
        FeModel m;
        m.add_node(Vector3d::Zero());
        SpringDamper s;
        s.i = 0;
        for (int i = 0; i < 3; ++i) { s.stiffness[static_cast<std::size_t>(i)] = k[i]; s.damping[static_cast<std::size_t>(i)] = c[i]; }
        s.R_WS = R;
        m.springs.push_back(s);
        m.masses.push_back({0, 1.0});
        const FeSystem sys = assemble(m);
        EXPECT_LT((block(sys.K, sys, 0, 0) - K_expected).norm(), 1e-9 * K_expected.norm());
        EXPECT_LT((block(sys.C, sys, 0, 0) - C_expected).norm(), 1e-12 * C_expected.norm());
    }
    {  // between two nodes: [[K, −K], [−K, K]], symmetric
        FeModel m;
        m.add_node(Vector3d::Zero());
        m.add_node(Vector3d(1.0, 0.0, 0.0));
        SpringDamper s;
        s.i = 0;
        s.j = 1;
        for (int i = 0; i < 3; ++i) s.stiffness[static_cast<std::size_t>(i)] = k[i];
        s.R_WS = R;
        m.springs.push_back(s);
        SpringDamper hold;  // ground node 0 in world axes so the system is not singular
        hold.i = 0;
        hold.stiffness = {1.0, 1.0, 1.0, 0.0, 0.0, 0.0};
        m.springs.push_back(hold);
        m.masses.push_back({0, 1.0});
        m.masses.push_back({1, 1.0});
        const FeSystem sys = assemble(m);
        EXPECT_LT((block(sys.K, sys, 0, 0) - K_expected - Eigen::Matrix3d::Identity()).norm(), 1e-9 * K_expected.norm());
        EXPECT_LT((block(sys.K, sys, 1, 1) - K_expected).norm(), 1e-9 * K_expected.norm());
        EXPECT_LT((block(sys.K, sys, 0, 1) + K_expected).norm(), 1e-9 * K_expected.norm());
        EXPECT_LT((block(sys.K, sys, 1, 0) + K_expected).norm(), 1e-9 * K_expected.norm());
        const MatrixXd D(sys.K);
        EXPECT_LT((D - D.transpose()).norm(), 1e-12 * D.norm());
    }
}

// A lumped mass with a direction (a tensioner's weights seen at a wire end) is an inertia m·e·eᵀ
// on the node's translations, with no weight; its mass-proportional damping is α·m·e·eᵀ.
TEST(FemLumpedMass, DirectionalMassIsMEETWithoutWeight) {
    const Vector3d e = Vector3d(1.0, 2.0, -0.5).normalized();
    const double m0 = 2.0, m = 75.0, alpha = 0.3;
    FeModel model;
    model.add_node(Vector3d::Zero());
    SpringDamper hold;
    hold.i = 0;
    hold.stiffness = {1e3, 1e3, 1e3, 0.0, 0.0, 0.0};
    model.springs.push_back(hold);
    model.masses.push_back({0, m0});
    model.masses.push_back({0, m, e});
    model.damping_groups[0] = Rayleigh{alpha, 0.0};
    const FeSystem sys = assemble(model);
    ASSERT_EQ(sys.n, 3);
    const Eigen::Matrix3d M_expected = m0 * Eigen::Matrix3d::Identity() + m * e * e.transpose();
    EXPECT_LT((MatrixXd(sys.M) - M_expected).norm(), 1e-13 * M_expected.norm());
    EXPECT_LT((MatrixXd(sys.C) - alpha * M_expected).norm(), 1e-13 * M_expected.norm());
    EXPECT_LT((sys.f_const - m0 * model.gravity_W).norm(), 1e-13);  // the isotropic mass's weight only
    // Along e the node oscillates with the total mass, across it with m0 alone: the generalised
    // eigenvalues of (K, M) are k/(m0 + m) once and k/m0 twice.
    Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> eig(MatrixXd(sys.K), MatrixXd(sys.M));
    EXPECT_NEAR(eig.eigenvalues()[0], 1e3 / (m0 + m), 1e-10);
    EXPECT_NEAR(eig.eigenvalues()[1], 1e3 / m0, 1e-9);
    EXPECT_NEAR(eig.eigenvalues()[2], 1e3 / m0, 1e-9);
}
