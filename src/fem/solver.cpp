#include "fem/solver.hpp"

#include <cholmod.h>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>
#include <fmt/format.h>

#include "core/error.hpp"

namespace railcosim::fem {

// CHOLMOD used directly (not through Eigen's wrapper) so that a solve reuses its workspace:
// cholmod_solve2 with persistent X, Y, E allocates nothing after the first call.
struct FactorisedSpd::Impl {
    cholmod_common c{};
    cholmod_factor* L = nullptr;
    cholmod_dense *X = nullptr, *Y = nullptr, *E = nullptr;
    std::vector<int> outer, inner;  // pattern of the analysed matrix, for refactorise()
    long analyses = 0;
    Impl() {
        cholmod_start(&c);
        // Simplicial LDLᵀ: no BLAS (and no BLAS threads) in factorisation or solve, so the
        // result is bit-for-bit repeatable; AMD ordering.
        c.supernodal = CHOLMOD_SIMPLICIAL;
        c.final_ll = 0;
        c.print = 0;
    }
    ~Impl() {
        cholmod_free_dense(&X, &c);
        cholmod_free_dense(&Y, &c);
        cholmod_free_dense(&E, &c);
        cholmod_free_factor(&L, &c);
        cholmod_finish(&c);
    }
    static cholmod_dense view(const double* data, std::size_t rows, std::size_t cols) {
        cholmod_dense d{};
        d.nrow = rows;
        d.ncol = cols;
        d.nzmax = rows * cols;
        d.d = rows;
        d.x = const_cast<double*>(data);
        d.xtype = CHOLMOD_REAL;
        d.dtype = CHOLMOD_DOUBLE;
        return d;
    }
};

namespace {
cholmod_sparse cholmod_view(const SparseMatrix& A) {
    cholmod_sparse S{};
    S.nrow = static_cast<std::size_t>(A.rows());
    S.ncol = static_cast<std::size_t>(A.cols());
    S.nzmax = static_cast<std::size_t>(A.nonZeros());
    S.p = const_cast<int*>(A.outerIndexPtr());
    S.i = const_cast<int*>(A.innerIndexPtr());
    S.x = const_cast<double*>(A.valuePtr());
    S.stype = -1;  // symmetric, lower part used
    S.itype = CHOLMOD_INT;
    S.xtype = CHOLMOD_REAL;
    S.dtype = CHOLMOD_DOUBLE;
    S.sorted = 1;
    S.packed = 1;
    return S;
}

bool same_pattern(const SparseMatrix& A, const std::vector<int>& outer, const std::vector<int>& inner) {
    return static_cast<std::size_t>(A.outerSize()) + 1 == outer.size() &&
           static_cast<std::size_t>(A.nonZeros()) == inner.size() &&
           std::equal(outer.begin(), outer.end(), A.outerIndexPtr()) &&
           std::equal(inner.begin(), inner.end(), A.innerIndexPtr());
}
}  // namespace

FactorisedSpd::FactorisedSpd(const SparseMatrix& A) : impl_(std::make_unique<Impl>()), n_(static_cast<int>(A.rows())) {
    factorise(A, /*reuse_analysis=*/false);
}

void FactorisedSpd::refactorise(const SparseMatrix& A) {
    RAILCOSIM_CHECK(A.rows() == n_ && A.cols() == n_, "refactorise: matrix size changed");
    factorise(A, same_pattern(A, impl_->outer, impl_->inner));
}

void FactorisedSpd::factorise(const SparseMatrix& A, bool reuse_analysis) {
    RAILCOSIM_CHECK(A.isCompressed(), "matrix must be compressed");
    cholmod_sparse S = cholmod_view(A);
    if (!reuse_analysis) {
        cholmod_free_factor(&impl_->L, &impl_->c);
        impl_->L = cholmod_analyze(&S, &impl_->c);
        ++impl_->analyses;
        impl_->outer.assign(A.outerIndexPtr(), A.outerIndexPtr() + A.outerSize() + 1);
        impl_->inner.assign(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
    }
    bool ok = impl_->L && cholmod_factorize(&S, impl_->L, &impl_->c) && impl_->c.status == CHOLMOD_OK &&
              impl_->L->minor == impl_->L->n;
    // LDLᵀ factorises symmetric indefinite matrices too: positive definite means every pivot of D
    // (stored first in each column of the simplicial factor) is positive.
    if (ok && !impl_->L->is_ll && !impl_->L->is_super) {
        const auto* Lp = static_cast<const int*>(impl_->L->p);
        const auto* Lx = static_cast<const double*>(impl_->L->x);
        for (std::size_t j = 0; j < impl_->L->n && ok; ++j) ok = Lx[Lp[j]] > 0.0;
    }
    if (!ok) {
        // Leave no half-made factor behind: the next refactorise() analyses afresh.
        cholmod_free_factor(&impl_->L, &impl_->c);
        impl_->outer.clear();
        impl_->inner.clear();
        throw NumericalError(fmt::format(
            "the system matrix ({} DOFs) could not be factorised: it is not positive definite. "
            "The model has a mechanism (an unsupported node or direction) or a negative stiffness.", n_));
    }
}

FactorisedSpd::~FactorisedSpd() = default;

void FactorisedSpd::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
    RAILCOSIM_CHECK(b.size() == n_, "rhs size");
    cholmod_dense B = Impl::view(b.data(), static_cast<std::size_t>(n_), 1);
    if (!cholmod_solve2(CHOLMOD_A, impl_->L, &B, nullptr, &impl_->X, nullptr, &impl_->Y, &impl_->E, &impl_->c))
        throw NumericalError("CHOLMOD solve failed");
    x.resize(n_);
    std::memcpy(x.data(), impl_->X->x, sizeof(double) * static_cast<std::size_t>(n_));
}

Eigen::MatrixXd FactorisedSpd::solve(const Eigen::MatrixXd& B) const {
    Eigen::MatrixXd X(B.rows(), B.cols());
    cholmod_dense Bd = Impl::view(B.data(), static_cast<std::size_t>(B.rows()), static_cast<std::size_t>(B.cols()));
    cholmod_dense* Xd = cholmod_solve(CHOLMOD_A, impl_->L, &Bd, &impl_->c);
    if (!Xd) throw NumericalError("CHOLMOD solve failed");
    std::memcpy(X.data(), Xd->x, sizeof(double) * static_cast<std::size_t>(B.size()));
    cholmod_free_dense(&Xd, &impl_->c);
    return X;
}

long FactorisedSpd::analyses() const { return impl_->analyses; }

long FactorisedSpd::factor_nonzeros() const {
    if (!impl_->L) return 0;  // after a refused refactorise()
    const auto* p = static_cast<const int*>(impl_->L->p);
    return impl_->L->is_super ? 0L : static_cast<long>(p[impl_->L->n]);
}

namespace {
SparseMatrix effective_matrix(const FeSystem& s, double dt, double beta, double gamma, double alpha) {
    const double w = 1.0 + alpha;  // exactly 1 for Newmark
    SparseMatrix A = s.M + (w * gamma * dt) * s.C + (w * beta * dt * dt) * s.K;
    A.makeCompressed();
    return A;
}
}  // namespace

Newmark::Newmark(const FeSystem& sys, double dt, double beta, double gamma, double alpha)
    : sys_(sys), dt_(dt), beta_(beta), gamma_(gamma), alpha_(alpha), A_(effective_matrix(sys, dt, beta, gamma, alpha)) {
    RAILCOSIM_CHECK(dt > 0.0, "time step must be positive");
    RAILCOSIM_CHECK(alpha <= 0.0 && alpha >= -1.0 / 3.0, "HHT alpha must lie in [-1/3, 0]");
    K_lower_ = sys.K.triangularView<Eigen::Lower>();
    C_lower_ = sys.C.triangularView<Eigen::Lower>();
    K_lower_.makeCompressed();
    C_lower_.makeCompressed();
    d_pred_.setZero(sys.n); v_pred_.setZero(sys.n); rhs0_.setZero(sys.n); rhs_.setZero(sys.n);
}

Newmark Newmark::hht(const FeSystem& sys, double dt, double alpha) {
    return Newmark(sys, dt, 0.25 * (1.0 - alpha) * (1.0 - alpha), 0.5 * (1.0 - 2.0 * alpha), alpha);
}

void Newmark::fuse_products() {
    if (alpha_ != 0.0) return;  // HHT: the two products (header)
    const int n = sys_.n;
    kc_outer_.assign(static_cast<std::size_t>(n) + 1, 0);
    kc_inner_.clear();
    kc_k_.clear();
    kc_c_.clear();
    kc_inner_.reserve(static_cast<std::size_t>(K_lower_.nonZeros() + C_lower_.nonZeros()));
    for (int j = 0; j < n; ++j) {  // merge the two sorted columns
        SparseMatrix::InnerIterator k(K_lower_, j), c(C_lower_, j);
        while (k || c) {
            const int rk = k ? static_cast<int>(k.row()) : n, rc = c ? static_cast<int>(c.row()) : n;
            const int r = std::min(rk, rc);
            kc_inner_.push_back(r);
            kc_k_.push_back(rk == r ? k.value() : 0.0);
            kc_c_.push_back(rc == r ? c.value() : 0.0);
            if (rk == r) ++k;
            if (rc == r) ++c;
        }
        kc_outer_[static_cast<std::size_t>(j) + 1] = static_cast<int>(kc_inner_.size());
    }
    fused_ = true;
}

void Newmark::predict(const FeState& s, const Eigen::VectorXd* f_nl_prev) {
    d_pred_ = s.d + dt_ * s.v + (0.5 * dt_ * dt_ * (1.0 - 2.0 * beta_)) * s.a;   // Eq. 11.5
    v_pred_ = s.v + (dt_ * (1.0 - gamma_)) * s.a;                                 // Eq. 11.6
    if (fused_) {
        // rhs0 = f_const − K d̃ − C ṽ over the lower triangle: entry (i, j), i > j, acts on row i
        // through column j and on row j through column i (symmetry).
        rhs0_ = sys_.f_const;
        const double* __restrict d = d_pred_.data();
        const double* __restrict v = v_pred_.data();
        double* __restrict y = rhs0_.data();
        const int* outer = kc_outer_.data();
        const int* inner = kc_inner_.data();
        const double* kk = kc_k_.data();
        const double* cc = kc_c_.data();
        for (int j = 0; j < sys_.n; ++j) {
            const double dj = d[j], vj = v[j];
            double yj = 0.0;
            for (int p = outer[j]; p < outer[j + 1]; ++p) {
                const int i = inner[p];
                if (i == j) {
                    yj += kk[p] * dj + cc[p] * vj;
                } else {
                    y[i] -= kk[p] * dj + cc[p] * vj;
                    yj += kk[p] * d[i] + cc[p] * v[i];
                }
            }
            y[j] -= yj;
        }
        t_next_ = s.t + dt_;
        return;
    }
    // K and C are symmetric: only their lower triangles are stored here and multiplied as
    // self-adjoint matrices, which halves the memory traffic of the step's two products.
    rhs0_.noalias() = sys_.f_const;
    rhs0_.noalias() -= K_lower_.selfadjointView<Eigen::Lower>() * d_pred_;
    if (C_lower_.nonZeros() > 0) rhs0_.noalias() -= C_lower_.selfadjointView<Eigen::Lower>() * v_pred_;
    if (alpha_ != 0.0) {
        // HHT: (1+α)(F' − C ṽ − K d̃) − α(F − C v − K d), the nonlinear part of F' added by the caller.
        rhs0_ *= 1.0 + alpha_;
        rhs_.noalias() = sys_.f_const;
        if (f_nl_prev) rhs_ += *f_nl_prev;
        rhs_.noalias() -= K_lower_.selfadjointView<Eigen::Lower>() * s.d;
        if (C_lower_.nonZeros() > 0) rhs_.noalias() -= C_lower_.selfadjointView<Eigen::Lower>() * s.v;
        rhs0_.noalias() -= alpha_ * rhs_;
    }
    t_next_ = s.t + dt_;
}

void Newmark::solve_base(FeState& trial) {
    A_.solve(rhs0_, trial.a);
    ++solves_;
    complete(trial);
}

void Newmark::apply_inverse(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
    A_.solve(b, x);
    ++solves_;
}

void Newmark::complete(FeState& trial) const {
    trial.d = d_pred_ + (beta_ * dt_ * dt_) * trial.a;
    trial.v = v_pred_ + (gamma_ * dt_) * trial.a;
    trial.t = t_next_;
}

double Newmark::update_at(std::span<const int> dofs, std::span<const double> a, FeState& trial) const {
    const double bdt2 = beta_dt2(), gdt = gamma_dt();
    double change = 0.0;
    for (std::size_t i = 0; i < dofs.size(); ++i) {
        const int k = dofs[i];
        const double d_new = d_pred_[k] + bdt2 * a[i];                             // Eq. 11.7
        change = std::max(change, std::abs(d_new - trial.d[k]));
        trial.a[k] = a[i];
        trial.d[k] = d_new;
        trial.v[k] = v_pred_[k] + gdt * a[i];                                     // Eq. 11.8
    }
    return change;
}

void Newmark::complete(std::span<const IndexRange> ranges, FeState& trial) const {
    const double bdt2 = beta_dt2(), gdt = gamma_dt();
    const double* __restrict ca = trial.a.data();
    const double* __restrict pd = d_pred_.data();
    const double* __restrict pv = v_pred_.data();
    double* __restrict cd = trial.d.data();
    double* __restrict cv = trial.v.data();
    for (const IndexRange& r : ranges)
        for (int i = r.first; i < r.last; ++i) {
            cd[i] = pd[i] + bdt2 * ca[i];                                          // Eq. 11.7
            cv[i] = pv[i] + gdt * ca[i];                                           // Eq. 11.8
        }
}

void Newmark::solve(const Eigen::VectorXd& f_nl, FeState& trial) {
    rhs_ = rhs0_ + (1.0 + alpha_) * f_nl;
    A_.solve(rhs_, trial.a);                                                        // Eq. 11.4
    ++solves_;
    trial.d = d_pred_ + (beta_ * dt_ * dt_) * trial.a;                              // Eq. 11.7
    trial.v = v_pred_ + (gamma_ * dt_) * trial.a;                                   // Eq. 11.8
    trial.t = t_next_;
}

}  // namespace railcosim::fem
