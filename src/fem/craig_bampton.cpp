// Craig–Bampton reduction (fem/craig_bampton.hpp; Craig & Kurdila, Fundamentals of Structural
// Dynamics, §19.3).
#include "fem/craig_bampton.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <ctime>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <numeric>

#include "core/error.hpp"

namespace railcosim::fem {

std::vector<char> cms_boundary_nodes(const FeModel& model) {
    const std::size_t nn = model.nodes.size();
    std::vector<char> b(nn, 0);
    std::vector<int> beam_degree(nn, 0);
    auto mark = [&](int node) {
        if (node >= 0) b[static_cast<std::size_t>(node)] = 1;
    };
    for (const Beam& e : model.beams) {
        ++beam_degree[static_cast<std::size_t>(e.i)];
        ++beam_degree[static_cast<std::size_t>(e.j)];
    }
    for (const Bar& e : model.bars) { mark(e.i); mark(e.j); }
    for (const SpringDamper& e : model.springs) { mark(e.i); mark(e.j); }
    for (const LumpedMass& m : model.masses) mark(m.node);
    for (const Constraint& c : model.constraints) {
        const auto fixed = std::count(c.fixed.begin(), c.fixed.end(), true);
        if (fixed > 0 && fixed < kDofsPerNode) mark(c.node);
    }
    for (std::size_t k = 0; k < nn; ++k)
        if (beam_degree[k] != 2) b[k] = 1;  // wire ends, junctions (and nodes with no beam)
    return b;
}

std::vector<int> free_dofs_of_nodes(const FeSystem& sys, const std::vector<char>& node_is_boundary) {
    std::vector<int> out;
    for (std::size_t node = 0; node < node_is_boundary.size(); ++node) {
        if (!node_is_boundary[node]) continue;
        for (int k = 0; k < kDofsPerNode; ++k) {
            const int f = sys.free_dof(static_cast<int>(node), k);
            if (f >= 0) out.push_back(f);
        }
    }
    std::sort(out.begin(), out.end());
    return out;
}

namespace {
// Union–find with path halving, for the connected components of the interior.
struct DisjointSets {
    std::vector<int> parent;
    explicit DisjointSets(int n) : parent(static_cast<std::size_t>(n)) { std::iota(parent.begin(), parent.end(), 0); }
    int find(int a) {
        while (parent[static_cast<std::size_t>(a)] != a) {
            auto& p = parent[static_cast<std::size_t>(a)];
            p = parent[static_cast<std::size_t>(p)];
            a = p;
        }
        return a;
    }
    void unite(int a, int b) {
        a = find(a);
        b = find(b);
        if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);  // root = smallest DOF
    }
};

using Triplets = std::vector<Eigen::Triplet<double>>;

// Dense blocks of one symmetric sparse matrix on a component: A_II and A_IB (columns = B_s).
void gather(const SparseMatrix& A, const CmsComponent& c, const std::vector<int>& local_of,
            const std::vector<int>& comp_of, const std::vector<int>& local_b, int s, Eigen::MatrixXd& aii,
            Eigen::MatrixXd& aib) {
    const auto ni = static_cast<Eigen::Index>(c.interior.size());
    aii.setZero(ni, ni);
    aib.setZero(ni, static_cast<Eigen::Index>(c.boundary.size()));
    for (Eigen::Index lj = 0; lj < ni; ++lj) {
        const int j = c.interior[static_cast<std::size_t>(lj)];
        for (SparseMatrix::InnerIterator it(A, j); it; ++it) {
            const auto i = static_cast<std::size_t>(it.row());
            if (comp_of[i] == s) aii(local_of[i], lj) = it.value();
            else if (local_b[i] >= 0) aib(lj, local_b[i]) = it.value();  // A_BI(i, j) = A_IB(j, i)
            else RAILCOSIM_CHECK(false, "Craig-Bampton: an interior DOF couples to another component");
        }
    }
}

void add_block(Triplets& t, const std::vector<int>& rows, const std::vector<int>& cols, const Eigen::MatrixXd& a) {
    for (Eigen::Index j = 0; j < a.cols(); ++j)
        for (Eigen::Index i = 0; i < a.rows(); ++i)
            if (a(i, j) != 0.0) t.emplace_back(rows[static_cast<std::size_t>(i)], cols[static_cast<std::size_t>(j)], a(i, j));
}

// Reduced blocks of one matrix A (M or C) on a component: BB += A_BI Ψ + Ψᵀ A_IB + Ψᵀ A_II Ψ,
// qB = Φᵀ (A_IB + A_II Ψ) (and its transpose), qq = Φᵀ A_II Φ.
void add_reduced(Triplets& t, const CmsComponent& c, const Eigen::MatrixXd& aii, const Eigen::MatrixXd& aib,
                 bool qq_identity) {
    if (aii.isZero(0.0) && aib.isZero(0.0)) return;
    const Eigen::MatrixXd aii_psi = aii * c.psi;
    const Eigen::MatrixXd bb = aib.transpose() * c.psi + c.psi.transpose() * aib + c.psi.transpose() * aii_psi;
    add_block(t, c.boundary_r, c.boundary_r, 0.5 * (bb + bb.transpose()));  // symmetric to round-off: make it exact
    const auto m = static_cast<int>(c.phi.cols());
    if (m == 0) return;
    std::vector<int> q(static_cast<std::size_t>(m));
    std::iota(q.begin(), q.end(), c.first_mode);
    const Eigen::MatrixXd qb = c.phi.transpose() * (aib + aii_psi);
    add_block(t, q, c.boundary_r, qb);
    add_block(t, c.boundary_r, q, qb.transpose());
    if (qq_identity) {
        for (int k = 0; k < m; ++k) t.emplace_back(c.first_mode + k, c.first_mode + k, 1.0);
    } else {
        const Eigen::MatrixXd qq = c.phi.transpose() * aii * c.phi;
        add_block(t, q, q, 0.5 * (qq + qq.transpose()));
    }
}

// The entries of A between two boundary DOFs.
void add_boundary_entries(Triplets& t, const SparseMatrix& A, const std::vector<int>& red_of) {
    for (int j = 0; j < A.outerSize(); ++j) {
        const int rj = red_of[static_cast<std::size_t>(j)];
        if (rj < 0) continue;
        for (SparseMatrix::InnerIterator it(A, j); it; ++it) {
            const int ri = red_of[static_cast<std::size_t>(it.row())];
            if (ri >= 0) t.emplace_back(ri, rj, it.value());
        }
    }
}
}  // namespace

CraigBampton::CraigBampton(const FeSystem& sys, std::span<const int> boundary, const CmsOptions& options)
    : sys_(sys), n_(sys.n) {
    const std::clock_t t0 = std::clock();
    const auto n = static_cast<std::size_t>(n_);
    RAILCOSIM_CHECK(options.cutoff_hz >= 0.0, "Craig-Bampton cut-off must be >= 0");
    red_of_.assign(n, -1);
    for (int k : boundary) {
        RAILCOSIM_CHECK(k >= 0 && k < n_, "Craig-Bampton: boundary DOF out of range");
        red_of_[static_cast<std::size_t>(k)] = 0;
    }
    for (std::size_t k = 0; k < n; ++k)
        if (red_of_[k] == 0) red_of_[k] = nb_++;
        else red_of_[k] = -1;

    // Components: connected sets of interior DOFs over the union pattern of K, M and C.
    DisjointSets ds(n_);
    const SparseMatrix* mats[] = {&sys.K, &sys.M, &sys.C};
    for (const SparseMatrix* A : mats) {
        if (A->nonZeros() == 0) continue;
        for (int j = 0; j < A->outerSize(); ++j) {
            if (red_of_[static_cast<std::size_t>(j)] >= 0) continue;
            for (SparseMatrix::InnerIterator it(*A, j); it; ++it)
                if (red_of_[static_cast<std::size_t>(it.row())] < 0) ds.unite(static_cast<int>(it.row()), j);
        }
    }
    comp_of_.assign(n, -1);
    local_of_.assign(n, -1);
    std::vector<int> comp_of_root(n, -1);
    for (std::size_t k = 0; k < n; ++k) {
        if (red_of_[k] >= 0) continue;
        const auto r = static_cast<std::size_t>(ds.find(static_cast<int>(k)));
        if (comp_of_root[r] < 0) {
            comp_of_root[r] = static_cast<int>(comps_.size());
            comps_.emplace_back();
        }
        const int s = comp_of_root[r];
        auto& c = comps_[static_cast<std::size_t>(s)];
        comp_of_[k] = s;
        local_of_[k] = static_cast<int>(c.interior.size());
        c.interior.push_back(static_cast<int>(k));  // k ascending: sorted
    }

    // Per component: B_s, the dense blocks, the modes and the constraint modes.
    const double lambda_cut = std::pow(2.0 * std::numbers::pi * options.cutoff_hz, 2);
    std::vector<int> local_b(n, -1);
    Triplets tK, tM, tC, tT;
    int next_mode = nb_;
    Eigen::MatrixXd kii, kib, mii, mib, cii, cib;
    for (std::size_t s = 0; s < comps_.size(); ++s) {
        CmsComponent& c = comps_[s];
        if (static_cast<int>(c.interior.size()) > options.max_component_dofs)
            throw NumericalError(fmt::format(
                "component-mode synthesis: an interior component has {} DOFs (more than {}): a beam chain with no "
                "boundary node inside it; add boundary nodes along it", c.interior.size(), options.max_component_dofs));
        for (const SparseMatrix* A : mats)
            for (int j : c.interior)
                for (SparseMatrix::InnerIterator it(*A, j); it; ++it)
                    if (red_of_[static_cast<std::size_t>(it.row())] >= 0) c.boundary.push_back(static_cast<int>(it.row()));
        std::sort(c.boundary.begin(), c.boundary.end());
        c.boundary.erase(std::unique(c.boundary.begin(), c.boundary.end()), c.boundary.end());
        for (std::size_t b = 0; b < c.boundary.size(); ++b) {
            local_b[static_cast<std::size_t>(c.boundary[b])] = static_cast<int>(b);
            c.boundary_r.push_back(red_of_[static_cast<std::size_t>(c.boundary[b])]);
        }
        const int si = static_cast<int>(s);
        gather(sys.K, c, local_of_, comp_of_, local_b, si, kii, kib);
        gather(sys.M, c, local_of_, comp_of_, local_b, si, mii, mib);
        if (sys.C.nonZeros() > 0) gather(sys.C, c, local_of_, comp_of_, local_b, si, cii, cib);
        else { cii.setZero(0, 0); cib.setZero(0, 0); }
        for (int b : c.boundary) local_b[static_cast<std::size_t>(b)] = -1;

        c.kii.compute(kii);
        if (c.kii.info() != Eigen::Success)
            throw NumericalError(fmt::format("component-mode synthesis: the interior stiffness of a component ({} DOFs, "
                                             "first free DOF {}) is not positive definite", c.interior.size(), c.interior[0]));
        c.psi = -c.kii.solve(kib);
        Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(kii, mii, Eigen::ComputeEigenvectors);
        if (eig.info() != Eigen::Success)
            throw NumericalError("component-mode synthesis: a component's eigenproblem failed (interior mass not positive definite)");
        Eigen::Index kept = 0;
        while (kept < eig.eigenvalues().size() && eig.eigenvalues()[kept] < lambda_cut) ++kept;
        c.highest_computed_hz = std::sqrt(std::max(eig.eigenvalues()[eig.eigenvalues().size() - 1], 0.0)) / (2.0 * std::numbers::pi);
        c.phi = eig.eigenvectors().leftCols(kept);
        c.omega_rad_s = eig.eigenvalues().head(kept).cwiseMax(0.0).cwiseSqrt();
        c.first_mode = next_mode;
        next_mode += static_cast<int>(kept);

        // K_r: the condensed boundary stiffness K_BI Ψ (symmetric), and Ω² on the modes.
        const Eigen::MatrixXd kbb = kib.transpose() * c.psi;
        add_block(tK, c.boundary_r, c.boundary_r, 0.5 * (kbb + kbb.transpose()));
        for (Eigen::Index k = 0; k < kept; ++k) tK.emplace_back(c.first_mode + k, c.first_mode + k, eig.eigenvalues()[k]);
        add_reduced(tM, c, mii, mib, /*qq_identity=*/true);
        if (cii.size() > 0) add_reduced(tC, c, cii, cib, false);
        // T's interior rows.
        for (std::size_t li = 0; li < c.interior.size(); ++li) {
            const int row = c.interior[li];
            const auto l = static_cast<Eigen::Index>(li);
            for (std::size_t b = 0; b < c.boundary.size(); ++b)
                if (c.psi(l, static_cast<Eigen::Index>(b)) != 0.0) tT.emplace_back(row, c.boundary_r[b], c.psi(l, static_cast<Eigen::Index>(b)));
            for (Eigen::Index k = 0; k < kept; ++k) tT.emplace_back(row, c.first_mode + k, c.phi(l, k));
        }
    }
    add_boundary_entries(tK, sys.K, red_of_);
    add_boundary_entries(tM, sys.M, red_of_);
    if (sys.C.nonZeros() > 0) add_boundary_entries(tC, sys.C, red_of_);
    for (std::size_t k = 0; k < n; ++k)
        if (red_of_[k] >= 0) tT.emplace_back(static_cast<int>(k), red_of_[k], 1.0);

    const int nr = next_mode;
    reduced_.n = nr;
    reduced_.K.resize(nr, nr);
    reduced_.M.resize(nr, nr);
    reduced_.C.resize(nr, nr);
    reduced_.K.setFromTriplets(tK.begin(), tK.end());
    reduced_.M.setFromTriplets(tM.begin(), tM.end());
    reduced_.C.setFromTriplets(tC.begin(), tC.end());
    reduced_.K.makeCompressed();
    reduced_.M.makeCompressed();
    reduced_.C.makeCompressed();
    T_.resize(n_, nr);
    T_.setFromTriplets(tT.begin(), tT.end());
    T_.makeCompressed();
    T_rows_ = T_;
    reduced_.f_const = reduce_load(sys.f_const);
    seconds_ = static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC;
}

int CraigBampton::largest_component_dofs() const {
    std::size_t m = 0;
    for (const auto& c : comps_) m = std::max(m, c.interior.size());
    return static_cast<int>(m);
}

void CraigBampton::expand(const Eigen::VectorXd& x, Eigen::VectorXd& d, const Eigen::VectorXd* residual_load) const {
    RAILCOSIM_CHECK(x.size() == reduced_.n, "Craig-Bampton expand: reduced vector size");
    d = T_ * x;
    if (!residual_load) return;
    RAILCOSIM_CHECK(residual_load->size() == n_, "Craig-Bampton expand: load size");
    Eigen::VectorXd b, y;
    for (const CmsComponent& c : comps_) {
        const auto ni = static_cast<Eigen::Index>(c.interior.size());
        b.resize(ni);
        for (Eigen::Index l = 0; l < ni; ++l) b[l] = (*residual_load)[c.interior[static_cast<std::size_t>(l)]];
        if (b.isZero(0.0)) continue;
        y = c.kii.solve(b);
        if (c.phi.cols() > 0) y.noalias() -= c.phi * (c.phi.transpose() * b).cwiseQuotient(c.omega_rad_s.cwiseAbs2());
        for (Eigen::Index l = 0; l < ni; ++l) d[c.interior[static_cast<std::size_t>(l)]] += y[l];
    }
}

double CraigBampton::value_at(int free_dof, const Eigen::VectorXd& x) const {
    double v = 0.0;
    for (Eigen::SparseMatrix<double, Eigen::RowMajor, int>::InnerIterator it(T_rows_, free_dof); it; ++it)
        v += it.value() * x[it.col()];
    return v;
}

void CraigBampton::reduce_load(std::span<const std::pair<int, double>> b, std::vector<std::pair<int, double>>& out) const {
    const std::size_t first = out.size();
    for (const auto& [k, v] : b)
        for (Eigen::SparseMatrix<double, Eigen::RowMajor, int>::InnerIterator it(T_rows_, k); it; ++it)
            out.emplace_back(static_cast<int>(it.col()), it.value() * v);
    // Sum duplicates (loads at several DOFs of one component share its columns).
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
              [](const auto& a, const auto& c) { return a.first < c.first; });
    std::size_t w = first;
    for (std::size_t r = first; r < out.size(); ++r) {
        if (w > first && out[w - 1].first == out[r].first) out[w - 1].second += out[r].second;
        else out[w++] = out[r];
    }
    out.resize(w);
}

void CraigBampton::add_residual(std::span<const std::pair<int, double>> b, Eigen::VectorXd& d) const {
    int s = -1;
    Eigen::VectorXd bl;
    for (const auto& [k, v] : b) {
        const int sk = comp_of_[static_cast<std::size_t>(k)];
        if (sk < 0) continue;
        RAILCOSIM_CHECK(s < 0 || s == sk, "Craig-Bampton add_residual: the load spans two components");
        if (s < 0) { s = sk; bl.setZero(static_cast<Eigen::Index>(comps_[static_cast<std::size_t>(s)].interior.size())); }
        bl[local_of_[static_cast<std::size_t>(k)]] += v;
    }
    if (s < 0) return;
    const CmsComponent& c = comps_[static_cast<std::size_t>(s)];
    Eigen::VectorXd y = c.kii.solve(bl);
    if (c.phi.cols() > 0) y.noalias() -= c.phi * (c.phi.transpose() * bl).cwiseQuotient(c.omega_rad_s.cwiseAbs2());
    for (std::size_t l = 0; l < c.interior.size(); ++l) d[c.interior[l]] += y[static_cast<Eigen::Index>(l)];
}

}  // namespace railcosim::fem
