#include "fem/solver.hpp"

#include <Eigen/CholmodSupport>
#include <fmt/format.h>

#include "core/error.hpp"

namespace railcosim::fem {

struct FactorisedSpd::Impl {
    Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower> llt;
};

FactorisedSpd::FactorisedSpd(const SparseMatrix& A) : impl_(std::make_unique<Impl>()), n_(static_cast<int>(A.rows())) {
    // Simplicial factorisation: deterministic (no multithreaded BLAS in the supernodal kernels).
    impl_->llt.setMode(Eigen::CholmodLDLt);
    impl_->llt.compute(A);
    if (impl_->llt.info() != Eigen::Success)
        throw NumericalError(fmt::format(
            "the system matrix ({} DOFs) could not be factorised: it is not positive definite. "
            "The model has a mechanism (an unsupported node or direction) or a negative stiffness.", n_));
}

FactorisedSpd::~FactorisedSpd() = default;

void FactorisedSpd::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const { x = impl_->llt.solve(b); }

Eigen::MatrixXd FactorisedSpd::solve(const Eigen::MatrixXd& B) const { return impl_->llt.solve(B); }

namespace {
SparseMatrix effective_matrix(const FeSystem& s, double dt, double beta, double gamma) {
    SparseMatrix A = s.M + (gamma * dt) * s.C + (beta * dt * dt) * s.K;
    A.makeCompressed();
    return A;
}
}  // namespace

Newmark::Newmark(const FeSystem& sys, double dt, double beta, double gamma)
    : sys_(sys), dt_(dt), beta_(beta), gamma_(gamma), A_(effective_matrix(sys, dt, beta, gamma)) {
    RAILCOSIM_CHECK(dt > 0.0, "time step must be positive");
    d_pred_.setZero(sys.n); v_pred_.setZero(sys.n); rhs0_.setZero(sys.n); rhs_.setZero(sys.n);
}

void Newmark::predict(const FeState& s) {
    d_pred_ = s.d + dt_ * s.v + (0.5 * dt_ * dt_ * (1.0 - 2.0 * beta_)) * s.a;   // Eq. 11.5
    v_pred_ = s.v + (dt_ * (1.0 - gamma_)) * s.a;                                 // Eq. 11.6
    rhs0_.noalias() = sys_.f_const;
    rhs0_.noalias() -= sys_.K * d_pred_;
    rhs0_.noalias() -= sys_.C * v_pred_;
    t_next_ = s.t + dt_;
}

void Newmark::solve(const Eigen::VectorXd& f_nl, FeState& trial) {
    rhs_ = rhs0_ + f_nl;
    A_.solve(rhs_, trial.a);                                                        // Eq. 11.4
    ++solves_;
    trial.d = d_pred_ + (beta_ * dt_ * dt_) * trial.a;                              // Eq. 11.7
    trial.v = v_pred_ + (gamma_ * dt_) * trial.a;                                   // Eq. 11.8
    trial.t = t_next_;
}

}  // namespace railcosim::fem
