// Component-mode synthesis (fem/craig_bampton.hpp, issue 19): the Craig–Bampton reduction of a
// beam against the closed-form beam modes, and of a small catenary against its full FE model
// (statics, the reduced matrices as Tᵀ A T, the eigenfrequencies as the cut-off rises).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "app/pipeline.hpp"
#include "core/error.hpp"
#include "fem/craig_bampton.hpp"
#include "fem/nonlinear.hpp"
#include "fem/solver.hpp"
#include "geometry/track_factory.hpp"
#include "io/case_loader.hpp"
#include "models/simulation.hpp"
#include "post/filter.hpp"
#include "post/statistics.hpp"

using namespace railcosim;

namespace {
const std::string kEn50318 = std::string(RAILCOSIM_SOURCE_DIR) + "/examples/en50318/300kmh.yaml";

models::CatenaryModel small_catenary(Case& kase, int elements_between_droppers) {
    kase = io::load_case(kEn50318);
    kase.catenary.spans = 2;
    kase.catenary.mesh.elements_between_droppers = elements_between_droppers;
    const auto track = geometry::make_track(kase.track);
    return models::build_catenary(kase.catenary, *track);
}

// A uniform Euler–Bernoulli beam along x, `elements` elements, pinned at both ends (translations
// fixed; torsion fixed at node 0 so that there is no mechanism). One bending plane is soft (EIy);
// the other bends with 100 EIy and EA, GJ are 100 EIy (per m²), so that the three lowest modes are
// the soft plane's (its n = 3 at 28 rad/s, the stiff plane's first at 31 rad/s for the values below),
// without a spread of stiffness so wide that the dense eigensolvers lose the low frequencies.
fem::FeModel pinned_beam(double L_m, int elements, double EI_Nm2, double rhoA_kg_m) {
    fem::FeModel m;
    for (int k = 0; k <= elements; ++k) m.add_node({L_m * k / elements, 0.0, 0.0});
    fem::BeamSection s;
    s.EIy = EI_Nm2;
    s.EIz = 100.0 * EI_Nm2;
    s.EA = 100.0 * EI_Nm2;
    s.GJ = 100.0 * EI_Nm2;
    s.mass_per_length = rhoA_kg_m;
    s.polar_inertia_per_length = 1e-2 * rhoA_kg_m;
    for (int k = 0; k < elements; ++k) {
        fem::Beam b;
        b.i = k;
        b.j = k + 1;
        b.section = s;
        b.geometric_stiffness = false;
        m.beams.push_back(b);
    }
    m.constraints.push_back({0, {true, true, true, true, false, false}});
    m.constraints.push_back(fem::Constraint::pinned(elements));
    m.gravity_W.setZero();
    return m;
}

Eigen::VectorXd sorted_frequencies_hz(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M) {
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> e(K, M, Eigen::EigenvaluesOnly);
    EXPECT_EQ(e.info(), Eigen::Success);
    return e.eigenvalues().cwiseMax(0.0).cwiseSqrt() / (2.0 * std::numbers::pi);
}
}  // namespace

// A pinned–pinned beam with only its two end nodes as boundary: one interior component. Its
// fixed-interface modes are the clamped–clamped beam's (the boundary rotations are held too):
// ω_n = (β_n L)² √(EI/ρA)/L², β_n L = 4.730040745, 7.853204624, 10.99560784 (Thomson, Theory of
// Vibration with Applications, App. D.1; Rao, Mechanical Vibrations, Table 8.1; both found with the
// search tool). The reduced system's frequencies approach the pinned–pinned ones, ω_n = (nπ)² √(EI/ρA)/L²,
// from above (a Rayleigh–Ritz subspace) as modes are added.
TEST(CraigBampton, BeamFixedInterfaceModesAreTheClampedBeamsAndTheReducedOnesThePinnedBeams) {
    const double L = 10.0, EI = 1000.0, rhoA = 1.0;
    const fem::FeModel model = pinned_beam(L, 40, EI, rhoA);
    const fem::FeSystem sys = fem::assemble(model);
    const std::vector<char> bnodes = fem::cms_boundary_nodes(model);
    EXPECT_EQ(std::count(bnodes.begin(), bnodes.end(), 1), 2);
    const std::vector<int> boundary = fem::free_dofs_of_nodes(sys, bnodes);
    const double scale = std::sqrt(EI / rhoA) / (L * L) / (2.0 * std::numbers::pi);  // Hz per (βL)²

    fem::CmsOptions all;
    all.cutoff_hz = 1e9;
    const fem::CraigBampton full_basis(sys, boundary, all);
    // On a straight beam along x the axial, torsional and two bending motions decouple exactly (K and
    // M have no entries between them), so the interior is four components; the soft plane's is the
    // one with the lowest frequency.
    ASSERT_EQ(full_basis.components(), 4);
    const auto& comps = full_basis.component_list();
    const auto& c = *std::min_element(comps.begin(), comps.end(),
                                      [](const auto& a, const auto& b) { return a.omega_rad_s[0] < b.omega_rad_s[0]; });
    EXPECT_EQ(c.interior.size(), 2u * 39u);  // one translation and one rotation of the 39 inner nodes
    const double beta_l[] = {4.730040745, 7.853204624, 10.99560784};
    double worst_cc = 0.0;
    for (int n = 0; n < 3; ++n) {
        const double f_exact = beta_l[n] * beta_l[n] * scale;
        worst_cc = std::max(worst_cc, std::abs(c.omega_rad_s[n] / (2.0 * std::numbers::pi) - f_exact) / f_exact);
    }
    // With every mode kept the reduction is a change of basis: the full FE frequencies.
    const Eigen::VectorXd f_fe = sorted_frequencies_hz(Eigen::MatrixXd(sys.K), Eigen::MatrixXd(sys.M));
    const Eigen::VectorXd f_all = sorted_frequencies_hz(Eigen::MatrixXd(full_basis.reduced().K),
                                                        Eigen::MatrixXd(full_basis.reduced().M));
    ASSERT_EQ(f_all.size(), f_fe.size());
    double worst_all = 0.0;
    for (int n = 0; n < 6; ++n) worst_all = std::max(worst_all, std::abs(f_all[n] - f_fe[n]) / f_fe[n]);
    double worst_fe = 0.0;  // the full FE model against the pinned–pinned closed form
    for (int n = 1; n <= 3; ++n) {
        const double f_exact = n * n * std::numbers::pi * std::numbers::pi * scale;
        worst_fe = std::max(worst_fe, std::abs(f_fe[n - 1] - f_exact) / f_exact);
    }
    std::printf("beam: clamped-clamped fixed-interface modes vs closed form %.2e; full FE vs pinned-pinned closed form "
                "%.2e; all modes kept vs full FE %.2e\n", worst_cc, worst_fe, worst_all);
    EXPECT_LT(worst_cc, 1e-5);   // the cubic Hermite elements' discretisation error: measured 4.0e-6
    EXPECT_LT(worst_fe, 1e-5);   // measured 2.1e-6
    // A change of basis; what is left is the dense eigensolvers' round-off, ε λ_max/λ_min ≈ 1e-7 on
    // this mesh (measured 2.7e-7).
    EXPECT_LT(worst_all, 1e-6);

    // Truncated: the first three (pinned–pinned) frequencies as the kept fixed-interface modes grow.
    std::printf("soft-plane modes kept | all kept | n=1,2,3 max relative error, reduced vs full FE\n");
    double previous = 1.0;
    for (int kept : {1, 2, 3, 5, 8}) {
        fem::CmsOptions o;
        o.cutoff_hz = 0.5 * (c.omega_rad_s[kept - 1] + c.omega_rad_s[kept]) / (2.0 * std::numbers::pi);
        const fem::CraigBampton cb(sys, boundary, o);
        const Eigen::VectorXd f = sorted_frequencies_hz(Eigen::MatrixXd(cb.reduced().K), Eigen::MatrixXd(cb.reduced().M));
        double worst = 0.0;
        for (int n = 0; n < 3; ++n) {
            EXPECT_GT(f[n], f_fe[n] * (1.0 - 1e-9));  // a Ritz subspace: never below the full model's
            worst = std::max(worst, (f[n] - f_fe[n]) / f_fe[n]);
        }
        std::printf("%21d | %8d | %.3e\n", kept, cb.modes(), worst);
        EXPECT_LT(worst, previous);
        previous = worst;
    }
    EXPECT_LT(previous, 5e-5);  // measured 2.35e-5 with 8 soft-plane modes
}

// The reduced matrices assembled block by block are Tᵀ A T with T the explicit transformation, on
// a small catenary (2 spans of EN 50318, 6 elements between droppers); K_qB vanishes and K_qq = Ω².
TEST(CraigBampton, ReducedMatricesAreTTransposeATOnACatenary) {
    Case kase;
    const models::CatenaryModel cat = small_catenary(kase, 6);
    const fem::FeSystem sys = fem::assemble(cat.fe);
    const std::vector<int> boundary = fem::free_dofs_of_nodes(sys, fem::cms_boundary_nodes(cat.fe));
    fem::CmsOptions o;
    o.cutoff_hz = 200.0;
    const fem::CraigBampton cb(sys, boundary, o);
    const fem::SparseMatrix& T = cb.transformation();
    auto rel = [](const fem::SparseMatrix& a, const fem::SparseMatrix& b) {
        return fem::SparseMatrix(a - b).norm() / b.norm();
    };
    const fem::SparseMatrix Kt = T.transpose() * sys.K * T, Mt = T.transpose() * sys.M * T, Ct = T.transpose() * sys.C * T;
    const double eK = rel(cb.reduced().K, Kt), eM = rel(cb.reduced().M, Mt), eC = rel(cb.reduced().C, Ct);
    const double ef = (cb.reduced().f_const - T.transpose() * sys.f_const).norm() / sys.f_const.norm();
    std::printf("%d DOFs -> %d (%d boundary, %d modes in %d components, largest %d DOFs); |K_r - TtKT| %.1e, M %.1e, "
                "C %.1e, f %.1e\n", sys.n, cb.size(), cb.boundary_size(), cb.modes(), cb.components(),
                cb.largest_component_dofs(), eK, eM, eC, ef);
    EXPECT_GT(cb.modes(), 0);
    EXPECT_LT(eK, 1e-12);
    EXPECT_LT(eM, 1e-12);
    EXPECT_LT(eC, 1e-12);
    EXPECT_LT(ef, 1e-14);
}

// Statics: K_r x = f_r expanded (with the residual flexibility of the interior loads) is K⁻¹ f to
// round-off, for the catenary's own constant load (gravity and pre-stress) and for a unit load at
// an interior contact-wire DOF; on the boundary DOFs even without the residual term; and a load on
// boundary DOFs alone is exact everywhere without it (the constraint modes span its response).
TEST(CraigBampton, StaticsAreExactOnACatenary) {
    Case kase;
    const models::CatenaryModel cat = small_catenary(kase, 6);
    const fem::FeSystem sys = fem::assemble(cat.fe);
    const std::vector<char> bnodes = fem::cms_boundary_nodes(cat.fe);
    const std::vector<int> boundary = fem::free_dofs_of_nodes(sys, bnodes);
    fem::CmsOptions o;
    o.cutoff_hz = 127.0;
    const fem::CraigBampton cb(sys, boundary, o);
    const fem::FactorisedSpd K(sys.K), Kr(cb.reduced().K);

    // An interior contact-wire node: one between the first two droppers of the second span.
    int interior_node = -1;
    for (int beam : cat.contact_wires.front().beams)
        if (const int node = cat.fe.beams[static_cast<std::size_t>(beam)].i; !bnodes[static_cast<std::size_t>(node)] && cat.fe.nodes[static_cast<std::size_t>(node)].p0_W.x() > 55.0) {
            interior_node = node;
            break;
        }
    ASSERT_GE(interior_node, 0);
    Eigen::VectorXd f_point = Eigen::VectorXd::Zero(sys.n);
    f_point[sys.free_dof(interior_node, 2)] = 1.0;
    Eigen::VectorXd f_boundary = Eigen::VectorXd::Zero(sys.n);  // the clamps' weight alone
    for (int k : boundary) f_boundary[k] = sys.f_const[k];

    struct Row { const char* name; const Eigen::VectorXd* f; };
    for (const Row& r : {Row{"constant load", &sys.f_const}, Row{"unit load at the wire", &f_point},
                         Row{"boundary load", &f_boundary}}) {
        Eigen::VectorXd d, x, d_r, d_plain;
        K.solve(*r.f, d);
        Kr.solve(cb.reduce_load(*r.f), x);
        cb.expand(x, d_r, r.f);
        cb.expand(x, d_plain);
        double boundary_err = 0.0;
        for (int k : boundary) boundary_err = std::max(boundary_err, std::abs(d_plain[k] - d[k]));
        const double scale = d.cwiseAbs().maxCoeff();
        const double with_r = (d_r - d).cwiseAbs().maxCoeff() / scale, without = (d_plain - d).cwiseAbs().maxCoeff() / scale;
        std::printf("%-22s max|d| %.3e: with residual flexibility %.1e, without %.1e (boundary DOFs %.1e)\n", r.name,
                    scale, with_r, without, boundary_err / scale);
        EXPECT_LT(with_r, 1e-10);
        EXPECT_LT(boundary_err / scale, 1e-10);
        if (r.f == &f_boundary) EXPECT_LT(without, 1e-10);
        else EXPECT_GT(without, 1e-6);  // the truncated interior modes' static part is not negligible
    }
}

// The reduced system's eigenfrequencies against the full model's (dense solvers, 2 spans of EN 50318
// with 6 elements between droppers): the first 50 frequencies' largest relative error falls as the
// components' cut-off rises (and no reduced frequency lies below the full one: a Ritz subspace).
TEST(CraigBampton, CatenaryFrequenciesConvergeAsTheCutoffRises) {
    Case kase;
    const models::CatenaryModel cat = small_catenary(kase, 6);
    const fem::FeSystem sys = fem::assemble(cat.fe);
    const std::vector<int> boundary = fem::free_dofs_of_nodes(sys, fem::cms_boundary_nodes(cat.fe));
    const Eigen::VectorXd f_full = sorted_frequencies_hz(Eigen::MatrixXd(sys.K), Eigen::MatrixXd(sys.M));
    constexpr int kCompared = 50;
    std::printf("%d DOFs; full model f_1 %.3f Hz, f_50 %.3f Hz\ncut-off Hz | reduced size | modes | max rel. error f_1..f_50 | "
                "f_50 error\n", sys.n, f_full[0], f_full[kCompared - 1]);
    double previous = 1e9;
    for (double cut : {0.0, 50.0, 127.0, 250.0, 500.0, 1000.0}) {
        fem::CmsOptions o;
        o.cutoff_hz = cut;
        const fem::CraigBampton cb(sys, boundary, o);
        const Eigen::VectorXd f = sorted_frequencies_hz(Eigen::MatrixXd(cb.reduced().K), Eigen::MatrixXd(cb.reduced().M));
        double worst = 0.0;
        for (int i = 0; i < kCompared; ++i) {
            EXPECT_GT(f[i], f_full[i] * (1.0 - 1e-9)) << "mode " << i << " at cut-off " << cut;
            worst = std::max(worst, (f[i] - f_full[i]) / f_full[i]);
        }
        std::printf("%10.0f | %12d | %5d | %24.3e | %.3e\n", cut, cb.size(), cb.modes(), worst,
                    (f[kCompared - 1] - f_full[kCompared - 1]) / f_full[kCompared - 1]);
        EXPECT_LE(worst, previous);
        previous = worst;
    }
    EXPECT_LT(previous, 1e-6);
}

namespace {
struct Sizes {
    int n = 0, boundary = 0, components = 0, largest = 0;
    long nnz_full = 0, factor_full = 0;
};

// The step's effective matrix A = M + γΔt C + βΔt² K (Newmark β = 1/4, γ = 1/2, as fem::Newmark).
fem::SparseMatrix effective(const fem::FeSystem& s, double dt) {
    fem::SparseMatrix A = s.M + (0.5 * dt) * s.C + (0.25 * dt * dt) * s.K;
    A.makeCompressed();
    return A;
}

// Sizes of the reduction of one case's catenary, printed as a table row per cut-off; the statics of
// its constant load checked against the full solve.
void report_reduction(const std::string& file, std::initializer_list<double> cutoffs, int spans = 0) {
    Case kase = io::load_case(file);
    if (spans > 0) kase.catenary.spans = spans;
    const auto track = geometry::make_track(kase.track);
    const models::CatenaryModel cat = models::build_catenary(kase.catenary, *track);
    const fem::FeSystem sys = fem::assemble(cat.fe);
    const double dt = models::time_step(kase);
    const std::vector<int> boundary = fem::free_dofs_of_nodes(sys, fem::cms_boundary_nodes(cat.fe));
    const fem::SparseMatrix A = effective(sys, dt);
    const auto t0 = std::chrono::steady_clock::now();
    const fem::FactorisedSpd LA(A);
    const double t_factor = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%s (%d spans): %d free DOFs, %d boundary (%.1f %%), dt %.3g ms; full effective matrix nnz %ld, LDLt "
                "factor nnz %ld (%.3f s)\n", file.substr(file.rfind("examples/")).c_str(), kase.catenary.spans, sys.n, static_cast<int>(boundary.size()),
                100.0 * static_cast<double>(boundary.size()) / sys.n, 1e3 * dt, static_cast<long>(A.nonZeros()),
                LA.factor_nonzeros(), t_factor);
    std::printf("cut-off Hz | components | largest DOFs | modes | reduced n | nnz A_r | nnz L_r | factor ratio | "
                "reduction CPU s | statics error\n");
    const fem::FactorisedSpd K(sys.K);
    Eigen::VectorXd d;
    K.solve(sys.f_const, d);
    for (double cut : cutoffs) {
        fem::CmsOptions o;
        o.cutoff_hz = cut;
        const fem::CraigBampton cb(sys, boundary, o);
        const fem::SparseMatrix Ar = effective(cb.reduced(), dt);
        const fem::FactorisedSpd LAr(Ar);
        const fem::FactorisedSpd Kr(cb.reduced().K);
        Eigen::VectorXd x, dr;
        Kr.solve(cb.reduced().f_const, x);
        cb.expand(x, dr, &sys.f_const);
        const double err = (dr - d).cwiseAbs().maxCoeff() / d.cwiseAbs().maxCoeff();
        std::printf("%10.0f | %10d | %12d | %5d | %9d | %7ld | %7ld | %12.3f | %15.3f | %.1e\n", cut, cb.components(),
                    cb.largest_component_dofs(), cb.modes(), cb.size(), static_cast<long>(Ar.nonZeros()),
                    LAr.factor_nonzeros(), static_cast<double>(LAr.factor_nonzeros()) / LA.factor_nonzeros(), cb.seconds(),
                    err);
        EXPECT_LT(err, 1e-10);
        EXPECT_LT(cb.size(), sys.n);
        EXPECT_LT(LAr.factor_nonzeros(), LA.factor_nonzeros());
    }
}
}  // namespace

// Stage 2 of the prototype: the boundary set from the catenary model (fem::cms_boundary_nodes: every
// node a dropper, claw mass, arm, support spring or lumped mass reaches, and the wires' ends and
// junctions) and the size of the reduced system at the filter term (127 Hz) and at the modal
// solver's EN 50318 default (169 Hz), against the full system's, for EN 50318 300 km/h and the
// benchmark catenary. The statics of each (the constant load) are exact.
TEST(CraigBampton, En50318AndBenchmarkReductionSizes) {
    report_reduction(kEn50318, {127.0, 169.0, 276.0});
    report_reduction(std::string(RAILCOSIM_SOURCE_DIR) + "/examples/benchmark/benchmark-300kmh.yaml", {127.0, 169.0, 276.0});
}

// A long line: EN 50318's catenary at 10, 20 and 40 spans, 169 Hz. The reduced size, its factor and
// the reduction time grow in proportion to the length (components are local), as the full system's.
TEST(CraigBampton, En50318ReductionGrowsInProportionToTheLineLength) {
    for (int spans : {20, 40}) report_reduction(kEn50318, {169.0}, spans);
}

namespace {
// A constant vertical force moving along the first contact wire, shared linearly between the two
// nodes of the element it is on (the same load vector b(t) for both solvers).
struct MovingLoad {
    std::vector<double> x;   // node positions along the wire (x, m), in order
    std::vector<int> node;
    int element_at(double s) const {
        const auto it = std::upper_bound(x.begin(), x.end(), s);
        return std::clamp(static_cast<int>(it - x.begin()) - 1, 0, static_cast<int>(x.size()) - 2);
    }
};
}  // namespace

namespace {
// Stage 3, linear part: the reduced system through the direct solver's Newmark step (fem::Newmark on
// cb.reduced()) against the full system, EN 50318 catenary, a 150 N upward force moving at 300 km/h
// along the contact wire for 0.2 s from the start of span 5, all droppers taut and no contact
// stiffness (the nonlinear forces are the next step). Prints the deviation of the loaded point's
// displacement (with and without the truncated modes' static part R_s b at the point) and of a
// dropper clamp, and the CPU of the two stepping loops.
void run_moving_load(double F, bool slack, std::initializer_list<double> cutoffs) {
    Case kase = io::load_case(kEn50318);
    const auto track = geometry::make_track(kase.track);
    const models::CatenaryModel cat = models::build_catenary(kase.catenary, *track);
    const fem::FeSystem sys = fem::assemble(cat.fe);
    const double dt = models::time_step(kase), V = 300.0 / 3.6, duration = 0.2;
    const fem::SlackBars bars(cat.fe, sys);
    const int steps = static_cast<int>(std::lround(duration / dt));
    const double x0 = cat.first_span_start_s + 4.0 * cat.span_length;
    MovingLoad path;
    for (int beam : cat.contact_wires.front().beams) {
        const auto& b = cat.fe.beams[static_cast<std::size_t>(beam)];
        if (path.node.empty()) { path.node.push_back(b.i); path.x.push_back(cat.fe.nodes[static_cast<std::size_t>(b.i)].p0_W.x()); }
        path.node.push_back(b.j);
        path.x.push_back(cat.fe.nodes[static_cast<std::size_t>(b.j)].p0_W.x());
    }
    RAILCOSIM_CHECK(std::is_sorted(path.x.begin(), path.x.end()), "wire nodes in order");
    auto load_at = [&](double t, std::array<std::pair<int, double>, 2>& b) {
        const double s = x0 + V * t;
        const int e = path.element_at(s);
        const double xi = std::clamp((s - path.x[e]) / (path.x[e + 1] - path.x[e]), 0.0, 1.0);
        b = {std::pair{sys.free_dof(path.node[e], 2), 1.0 - xi}, std::pair{sys.free_dof(path.node[e + 1], 2), xi}};
    };
    // A dropper clamp on the contact wire in the loaded span, watched as well.
    int clamp_dof = -1;
    for (std::size_t k = 0; k < cat.dropper_s.size(); ++k)
        if (cat.dropper_s[k] > x0 + 5.0) { clamp_dof = sys.free_dof(cat.cw_dropper_nodes[k], 2); break; }
    RAILCOSIM_CHECK(clamp_dof >= 0, "a clamp in the span");

    // Full system.
    const fem::FactorisedSpd K(sys.K);
    fem::FeState s;
    s.resize(sys.n);
    K.solve(sys.f_const, s.d);
    const Eigen::VectorXd d_static = s.d;
    std::vector<double> u_full(static_cast<std::size_t>(steps)), c_full(static_cast<std::size_t>(steps));
    std::array<std::pair<int, double>, 2> b{};
    double cpu_full = 0.0;
    long slack_full = 0, solves_full = 0;
    {
        fem::Newmark nm(sys, dt);
        Eigen::VectorXd f = Eigen::VectorXd::Zero(sys.n);
        fem::FeState trial = s;
        const std::clock_t c0 = std::clock();
        for (int k = 0; k < steps; ++k) {
            nm.predict(s);
            load_at(nm.next_time(), b);
            // Fixed-point iteration on the droppers' slack compensation (thesis Eq. 5.10), as the
            // direct step converges it: re-solved until the droppers' DOFs stop moving.
            trial.d = s.d;
            for (int it = 0; it < 100; ++it) {
                f.setZero();
                for (const auto& [dof, w] : b) f[dof] += F * w;
                if (slack) {
                    const int n_slack = bars.add_compensation(trial.d, f);
                    if (it == 0) slack_full += n_slack;
                }
                const Eigen::VectorXd before = trial.d;
                nm.solve(f, trial);
                ++solves_full;
                if (!slack || (trial.d - before).cwiseAbs().maxCoeff() < 1e-13) break;
            }
            s = trial;
            u_full[k] = b[0].second * (s.d[b[0].first] - d_static[b[0].first]) + b[1].second * (s.d[b[1].first] - d_static[b[1].first]);
            c_full[k] = s.d[clamp_dof] - d_static[clamp_dof];
        }
        cpu_full = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    }
    double amp = 0.0, amp_c = 0.0;
    for (int k = 0; k < steps; ++k) { amp = std::max(amp, std::abs(u_full[k])); amp_c = std::max(amp_c, std::abs(c_full[k])); }
    std::printf("EN 50318, %.0f N%s, %d full DOFs, %d steps of %.3g ms: full Newmark %.2f s CPU (%ld solves, %ld slack "
                "dropper-steps); loaded point max %.3e m, clamp %.3e m\n", F, slack ? " with dropper slack" : "", sys.n,
                steps, 1e3 * dt, cpu_full, solves_full, slack_full, amp, amp_c);
    std::printf("cut-off Hz | reduced n | max dev. point (with R_s) | without R_s | max dev. clamp | reduced CPU s | ratio\n");
    const std::vector<int> boundary = fem::free_dofs_of_nodes(sys, fem::cms_boundary_nodes(cat.fe));
    for (double cut : cutoffs) {
        fem::CmsOptions o;
        o.cutoff_hz = cut;
        const fem::CraigBampton cb(sys, boundary, o);
        const fem::FeSystem& red = cb.reduced();
        const fem::FactorisedSpd Kr(red.K);
        fem::FeState r;
        r.resize(red.n);
        Kr.solve(red.f_const, r.d);
        fem::FeState trial = r;
        fem::Newmark nm(red, dt);
        Eigen::VectorXd f = Eigen::VectorXd::Zero(red.n), scratch = Eigen::VectorXd::Zero(sys.n);
        std::vector<std::pair<int, double>> br;
        double dev = 0.0, dev_plain = 0.0, dev_c = 0.0, cpu = 0.0;
        long slack_red = 0, solves_red = 0;
        Eigen::VectorXd d_b = Eigen::VectorXd::Zero(sys.n), f_b = Eigen::VectorXd::Zero(sys.n);
        std::vector<int> bar_dofs;  // the droppers' DOFs: boundary DOFs, so the reduced state holds them
        for (std::size_t k = 0; k < bars.size(); ++k)
            for (int dof : bars.dofs(k)) if (dof >= 0) bar_dofs.push_back(dof);
        const Eigen::VectorXd x_static = r.d;
        for (int k = 0; k < steps; ++k) {
            const std::clock_t c0 = std::clock();
            nm.predict(r);
            load_at(nm.next_time(), b);
            br.clear();
            cb.reduce_load(b, br);
            trial.d = r.d;
            for (int it = 0; it < 100; ++it) {
                f.setZero();
                for (const auto& [j, v] : br) f[j] += F * v;
                if (slack) {
                    // The droppers act on boundary DOFs: their elongation and compensation are the
                    // direct solver's, read and applied through the identity rows of T.
                    for (int dof : bar_dofs) { d_b[dof] = trial.d[cb.reduced_of(dof)]; f_b[dof] = 0.0; }
                    const int n_slack = bars.add_compensation(d_b, f_b);
                    if (it == 0) slack_red += n_slack;
                    for (int dof : bar_dofs) f[cb.reduced_of(dof)] += f_b[dof];
                }
                const Eigen::VectorXd before = trial.d;
                nm.solve(f, trial);
                ++solves_red;
                if (!slack || (trial.d - before).cwiseAbs().maxCoeff() < 1e-13) break;
            }
            r = trial;
            cpu += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
            // The loaded point: T rows, and the truncated modes' static part F bᵀ R_s b.
            double u = 0.0;
            for (const auto& [dof, w] : b) u += w * (cb.value_at(dof, r.d) - cb.value_at(dof, x_static));
            cb.add_residual(b, scratch);
            double ur = 0.0;
            for (const auto& [dof, w] : b) ur += w * F * scratch[dof];
            for (const auto& [dof, w] : b)
                if (const int c = cb.component_of(dof); c >= 0)
                    for (int i : cb.component_list()[static_cast<std::size_t>(c)].interior) scratch[i] = 0.0;
            dev = std::max(dev, std::abs(u + ur - u_full[k]));
            dev_plain = std::max(dev_plain, std::abs(u - u_full[k]));
            dev_c = std::max(dev_c, std::abs(cb.value_at(clamp_dof, r.d) - cb.value_at(clamp_dof, x_static) - c_full[k]));
        }
        std::printf("%10.0f | %9d | %25.3e | %11.3e | %14.3e | %13.2f | %.3f | %ld solves, %ld slack dropper-steps\n", cut,
                    red.n, dev / amp, dev_plain / amp, dev_c / amp_c, cpu, cpu / cpu_full, solves_red, slack_red);
        EXPECT_LT(dev, dev_plain);  // the residual flexibility brings the loaded point closer
        // At and above the filter term (127 Hz); measured 2.6e-3 / 1.4e-3 of the loaded point's largest
        // displacement at 127 / 169 Hz with 150 N (3.0e-3 / 1.1e-3 with 400 N and slack droppers); 80 Hz
        // is printed for the table (7.5e-3).
        if (cut >= 127.0) EXPECT_LT(dev, 5e-3 * amp);
        EXPECT_LT(cpu, cpu_full);
    }
}
}  // namespace

TEST(CraigBampton, MovingLoadOnEn50318ThroughTheNewmarkStep) { run_moving_load(150.0, false, {80.0, 127.0, 169.0}); }

// The same with a force large enough that droppers go slack, their compensation iterated to
// convergence in both solvers within each step.
TEST(CraigBampton, MovingLoadOnEn50318WithSlackDroppers) { run_moving_load(400.0, true, {127.0, 169.0}); }

namespace {
// Contact-force statistics of a moving lumped pantograph: the EN 50318 quantities of the force
// low-passed at 20 Hz (post::lowpass_zero_phase, order 4, as the analysis does), after the first
// 0.1 s (the start's transient: the pantograph is switched on at t = 0).
post::ContactForceStatistics stats_of(const std::vector<double>& raw, double dt) {
    const std::vector<double> filtered = post::lowpass_zero_phase(raw, 1.0 / dt, 20.0, 4);
    const auto skip = static_cast<std::ptrdiff_t>(std::lround(0.1 / dt));
    return post::contact_force_statistics(std::vector<double>(filtered.begin() + skip, filtered.end()),
                                          std::vector<double>(raw.begin() + skip, raw.end()));
}
}  // namespace

// Stage 3 with a contact: a one-mass pantograph [A: a toy, not the EN 50318 pantograph model; m =
// 10 kg, c = 50 N·s/m, static uplift 120 N, contact stiffness 50 kN/m, chosen only to excite the
// catenary as a pantograph does] moving at 300 km/h over span 5 (0.6 s, 4 800 steps), contact by
// penalty on the wire's height p0_z + d_z at the point, solved exactly in each step as the direct
// solver's low-rank route does (base solve, the load's column A⁻¹ b, one scalar equation with the
// pantograph's Newmark step). Reduced: the point's displacement from T's rows plus bᵀ R_s b·F in
// series with the contact stiffness (the truncated modes' static flexibility). Droppers taut.
TEST(CraigBampton, LumpedPantographContactForceStatisticsOnEn50318) {
    Case kase = io::load_case(kEn50318);
    const auto track = geometry::make_track(kase.track);
    const models::CatenaryModel cat = models::build_catenary(kase.catenary, *track);
    const fem::FeSystem sys = fem::assemble(cat.fe);
    const double dt = models::time_step(kase), V = 300.0 / 3.6, duration = 0.6;
    const double m_p = 10.0, c_p = 50.0, F0 = 120.0, k_c = 50e3, bdt2 = 0.25 * dt * dt, gdt = 0.5 * dt;
    const int steps = static_cast<int>(std::lround(duration / dt));
    const double x0 = cat.first_span_start_s + 4.0 * cat.span_length;
    MovingLoad path;
    for (int beam : cat.contact_wires.front().beams) {
        const auto& b = cat.fe.beams[static_cast<std::size_t>(beam)];
        if (path.node.empty()) { path.node.push_back(b.i); path.x.push_back(cat.fe.nodes[static_cast<std::size_t>(b.i)].p0_W.x()); }
        path.node.push_back(b.j);
        path.x.push_back(cat.fe.nodes[static_cast<std::size_t>(b.j)].p0_W.x());
    }
    struct Point { std::array<std::pair<int, double>, 2> b; double z0; };
    auto point_at = [&](double t) {
        const double s = x0 + V * t;
        const int e = path.element_at(s);
        const double xi = std::clamp((s - path.x[e]) / (path.x[e + 1] - path.x[e]), 0.0, 1.0);
        const auto& n0 = cat.fe.nodes[static_cast<std::size_t>(path.node[e])].p0_W;
        const auto& n1 = cat.fe.nodes[static_cast<std::size_t>(path.node[e + 1])].p0_W;
        return Point{{std::pair{sys.free_dof(path.node[e], 2), 1.0 - xi}, std::pair{sys.free_dof(path.node[e + 1], 2), xi}},
                     (1.0 - xi) * n0.z() + xi * n1.z()};
    };
    // The pantograph's step: z_p = P − Q F after its Newmark predictor (m a = F0 − F − c v).
    struct Panto { double z = 0, v = 0, a = 0; };
    auto contact = [&](const Panto& p, double h_base, double flex, double& F, Panto& next) {
        const double zt = p.z + dt * p.v + 0.25 * dt * dt * p.a, vt = p.v + 0.5 * dt * p.a;  // β = 1/4, γ = 1/2
        const double den = m_p + c_p * gdt;
        const double P = zt + bdt2 * (F0 - c_p * vt) / den, Q = bdt2 / den;
        F = std::max(0.0, k_c * (P - h_base) / (1.0 + k_c * (Q + flex)));
        next.a = (F0 - F - c_p * vt) / den;
        next.z = zt + bdt2 * next.a;
        next.v = vt + gdt * next.a;
    };

    // Full system.
    std::vector<double> f_full(static_cast<std::size_t>(steps));
    double cpu_full = 0.0;
    {
        const fem::FactorisedSpd K(sys.K);
        fem::FeState s, trial;
        s.resize(sys.n);
        K.solve(sys.f_const, s.d);
        trial = s;
        fem::Newmark nm(sys, dt);
        Eigen::VectorXd bvec = Eigen::VectorXd::Zero(sys.n), z, a_base;
        const Point p0 = point_at(0.0);
        Panto p{p0.z0 + p0.b[0].second * s.d[p0.b[0].first] + p0.b[1].second * s.d[p0.b[1].first] + F0 / k_c, 0, 0}, pn;
        const std::clock_t c0 = std::clock();
        for (int k = 0; k < steps; ++k) {
            nm.predict(s);
            nm.solve_base(trial);
            const Point pt = point_at(nm.next_time());
            for (const auto& [dof, w] : pt.b) bvec[dof] = w;
            nm.apply_inverse(bvec, z);
            for (const auto& [dof, w] : pt.b) bvec[dof] = 0.0;
            double h = pt.z0, W = 0.0;
            for (const auto& [dof, w] : pt.b) { h += w * trial.d[dof]; W += w * bdt2 * z[dof]; }
            double F = 0.0;
            contact(p, h, W, F, pn);
            trial.a += F * z;
            nm.complete(trial);
            s = trial;
            p = pn;
            f_full[static_cast<std::size_t>(k)] = F;
        }
        cpu_full = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    }
    const post::ContactForceStatistics full = stats_of(f_full, dt);
    std::printf("EN 50318, lumped pantograph %.0f N at 300 km/h, %d steps, 20 Hz: full Fm %.3f N, sigma %.3f, max %.3f, min "
                "%.3f, Fm+3s %.3f, Fm-3s %.3f, loss %.2f %%, %.2f s CPU\n", F0, steps, full.mean_N, full.std_N, full.max_N,
                full.min_N, full.stat_max_N, full.stat_min_N, full.loss_of_contact_percent, cpu_full);
    std::printf("cut-off Hz | with R_s | deviation %%: Fm | sigma | max | min | Fm+3s | Fm-3s (of Fm) | CPU s | ratio\n");
    const std::vector<int> boundary = fem::free_dofs_of_nodes(sys, fem::cms_boundary_nodes(cat.fe));
    for (double cut : {127.0, 169.0}) {
        fem::CmsOptions o;
        o.cutoff_hz = cut;
        const fem::CraigBampton cb(sys, boundary, o);
        const fem::FeSystem& red = cb.reduced();
        for (bool with_r : {true, false}) {
            const fem::FactorisedSpd Kr(red.K);
            fem::FeState s, trial;
            s.resize(red.n);
            Kr.solve(red.f_const, s.d);
            trial = s;
            fem::Newmark nm(red, dt);
            Eigen::VectorXd bvec = Eigen::VectorXd::Zero(red.n), z, scratch = Eigen::VectorXd::Zero(sys.n);
            // The start: the static state with the constant load's interior residual at the point.
            Eigen::VectorXd d_start;
            cb.expand(s.d, d_start, &sys.f_const);
            Eigen::VectorXd d_plain;
            cb.expand(s.d, d_plain);
            const Eigen::VectorXd offset = d_start - d_plain;  // R f_const: constant in time
            const Point p0 = point_at(0.0);
            Panto p{p0.z0 + p0.b[0].second * d_start[p0.b[0].first] + p0.b[1].second * d_start[p0.b[1].first] + F0 / k_c, 0, 0}, pn;
            std::vector<double> f_red(static_cast<std::size_t>(steps));
            std::vector<std::pair<int, double>> br;
            const std::clock_t c0 = std::clock();
            for (int k = 0; k < steps; ++k) {
                nm.predict(s);
                nm.solve_base(trial);
                const Point pt = point_at(nm.next_time());
                br.clear();
                cb.reduce_load(pt.b, br);
                for (const auto& [j, v] : br) bvec[j] = v;
                nm.apply_inverse(bvec, z);
                double h = pt.z0, W = 0.0;
                for (const auto& [j, v] : br) { h += v * trial.d[j]; W += v * bdt2 * z[j]; bvec[j] = 0.0; }
                double flex = 0.0;
                if (with_r) {
                    cb.add_residual(pt.b, scratch);
                    for (const auto& [dof, w] : pt.b) flex += w * scratch[dof];
                    for (const auto& [dof, w] : pt.b)
                        if (const int c = cb.component_of(dof); c >= 0)
                            for (int i : cb.component_list()[static_cast<std::size_t>(c)].interior) scratch[i] = 0.0;
                }
                for (const auto& [dof, w] : pt.b) h += w * offset[dof];
                double F = 0.0;
                contact(p, h, W + flex, F, pn);
                trial.a += F * z;
                nm.complete(trial);
                s = trial;
                p = pn;
                f_red[static_cast<std::size_t>(k)] = F;
            }
            const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
            const post::ContactForceStatistics r = stats_of(f_red, dt);
            auto pct = [](double a, double b) { return 100.0 * (a - b) / std::abs(b); };
            const double dev[] = {pct(r.mean_N, full.mean_N), pct(r.std_N, full.std_N), pct(r.max_N, full.max_N),
                                  pct(r.min_N, full.min_N), pct(r.stat_max_N, full.stat_max_N),
                                  // Fm − 3σ is 2.3 N here: relative to Fm, the bound the project set for a
                                  // statistic near zero (docs/modal-solver.md, the two-pantograph case).
                                  100.0 * (r.stat_min_N - full.stat_min_N) / std::abs(full.mean_N)};
            std::printf("%10.0f | %8s | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %5.2f | %.3f\n", cut, with_r ? "yes" : "no",
                        dev[0], dev[1], dev[2], dev[3], dev[4], dev[5], cpu, cpu / cpu_full);
            if (with_r) {
                for (double d : dev) EXPECT_LT(std::abs(d), 1.0);  // the bar, every statistic
                EXPECT_LT(cpu, cpu_full);
            }
        }
    }
}
