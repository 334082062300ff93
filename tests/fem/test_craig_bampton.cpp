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
#include "fem/craig_bampton.hpp"
#include "fem/solver.hpp"
#include "geometry/track_factory.hpp"
#include "io/case_loader.hpp"
#include "models/simulation.hpp"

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
// fixed; torsion fixed at node 0 so that there is no mechanism). Lateral bending about y (motion in
// z) is the soft plane: EIz, EA, GJ are 10⁴ times stiffer so that the lowest modes are z-bending.
fem::FeModel pinned_beam(double L_m, int elements, double EI_Nm2, double rhoA_kg_m) {
    fem::FeModel m;
    for (int k = 0; k <= elements; ++k) m.add_node({L_m * k / elements, 0.0, 0.0});
    fem::BeamSection s;
    s.EIy = EI_Nm2;
    s.EIz = 1e4 * EI_Nm2;
    s.EA = 1e4 * EI_Nm2;
    s.GJ = 1e4 * EI_Nm2;
    s.mass_per_length = rhoA_kg_m;
    s.polar_inertia_per_length = 1e-6 * rhoA_kg_m;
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
    ASSERT_EQ(full_basis.components(), 1);
    const auto& c = full_basis.component_list()[0];
    const double beta_l[] = {4.730040745, 7.853204624, 10.99560784};
    // The component's soft-plane modes are its lowest three (the stiff plane starts 100× higher).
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
    std::printf("beam: clamped-clamped fixed-interface modes vs closed form %.2e; all modes kept vs full FE %.2e\n",
                worst_cc, worst_all);
    EXPECT_LT(worst_cc, 1e-5);   // measured 2.6e-7: the cubic Hermite elements' discretisation error
    EXPECT_LT(worst_all, 1e-9);  // measured 1e-12

    // Truncated: the first three pinned–pinned frequencies as the kept fixed-interface modes grow.
    std::printf("kept soft-plane modes | pinned-pinned n=1,2,3 relative error (reduced vs closed form)\n");
    double previous = 1.0;
    for (int kept : {3, 5, 8, 12}) {
        fem::CmsOptions o;
        o.cutoff_hz = 0.5 * (c.omega_rad_s[kept - 1] + c.omega_rad_s[kept]) / (2.0 * std::numbers::pi);
        const fem::CraigBampton cb(sys, boundary, o);
        const Eigen::VectorXd f = sorted_frequencies_hz(Eigen::MatrixXd(cb.reduced().K), Eigen::MatrixXd(cb.reduced().M));
        double worst = 0.0;
        for (int n = 1; n <= 3; ++n) {
            const double f_exact = n * n * std::numbers::pi * std::numbers::pi * scale;
            EXPECT_GT(f[n - 1], f_fe[n - 1] * (1.0 - 1e-12));  // a Ritz subspace: never below the full model's
            worst = std::max(worst, std::abs(f[n - 1] - f_exact) / f_exact);
        }
        std::printf("%21d | %.3e\n", cb.modes(), worst);
        EXPECT_LT(worst, previous);
        previous = worst;
    }
    EXPECT_LT(previous, 1e-5);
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
void report_reduction(const std::string& file, std::initializer_list<double> cutoffs) {
    Case kase = io::load_case(file);
    const auto track = geometry::make_track(kase.track);
    const models::CatenaryModel cat = models::build_catenary(kase.catenary, *track);
    const fem::FeSystem sys = fem::assemble(cat.fe);
    const double dt = models::time_step(kase);
    const std::vector<int> boundary = fem::free_dofs_of_nodes(sys, fem::cms_boundary_nodes(cat.fe));
    const fem::SparseMatrix A = effective(sys, dt);
    const auto t0 = std::chrono::steady_clock::now();
    const fem::FactorisedSpd LA(A);
    const double t_factor = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%s: %d free DOFs, %d boundary (%.1f %%), dt %.3g ms; full effective matrix nnz %ld, LDLt factor nnz %ld "
                "(%.3f s)\n", file.substr(file.rfind("examples/")).c_str(), sys.n, static_cast<int>(boundary.size()),
                100.0 * static_cast<double>(boundary.size()) / sys.n, 1e3 * dt, static_cast<long>(A.nonZeros()),
                LA.factor_nonzeros(), t_factor);
    std::printf("cut-off Hz | components | largest DOFs | modes | reduced n | nnz A_r | nnz L_r | factor ratio | "
                "reduction s | statics error\n");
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
        std::printf("%10.0f | %10d | %12d | %5d | %9d | %7ld | %7ld | %12.3f | %11.3f | %.1e\n", cut, cb.components(),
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
