// Linear solvers over an assembled FeSystem: a factorised SPD matrix (CHOLMOD), the static
// solution and the second-order integrators of the FE side: Newmark's average acceleration
// (thesis §5.3, Eq. 11.4–11.8) and HHT-α.
//
// Integrator contract (SecondOrderIntegrator below; docs/conventions.md §2; compare MFEM's
// SecondOrderODESolver::Step):
// the structure gives M, C, K and constant loads f_const; the caller supplies the nonlinear
// forces f_nl (dropper slack compensation Eq. 5.10, contact Eq. 5.9) for a trial state. One step is
//
//     predict(state [, f_nl of state])    start the step; Newmark:
//                                         d̃ = d + Δt v + Δt²/2 (1−2β) a,  ṽ = v + Δt (1−γ) a
//     solve_base(trial)                   the step without nonlinear forces: a_base, d, v, t
//     repeat: the caller's iteration on f_nl, with either
//       solve(f_nl, trial)                one full solve: A a' = r0 + w f_nl, then d', v'
//       or the low-rank route: a' = a_base + Σ_j A⁻¹ b_j (w c_j), the columns A⁻¹ b_j from
//       apply_inverse(b_j), and update_at(dofs, a', trial) / complete(ranges, trial) giving
//       d' = d̃ + βΔt² a',  v' = ṽ + γΔt a' where a' changed
//     until the trial converges; state = trial
//
// In/out rules, for every implementation:
//  - predict reads the committed state (t, d, v, a) and, when needs_previous_nonlinear_force(),
//    the nonlinear forces at that state (f_nl_prev, size n; else it may be null). It keeps what
//    the step needs; the state may change afterwards.
//  - nonlinear_weight() w multiplies the end-of-step nonlinear forces in the right-hand side (1
//    for Newmark, 1 + α for HHT): a nonlinear force of coefficient c on a unit load b moves the
//    acceleration by A⁻¹ b · (w c).
//  - update_at and complete write t, d and v of `trial` from its acceleration, DOF by DOF, with
//    the same arithmetic as solve: a trial assembled from the low-rank route is the full solve's
//    to round-off (LowRank.* tests).
//  - No allocation in predict, solve_base, solve, apply_inverse, update_at or complete.
// The effective matrix is factorised once, in the constructor. β = 1/4, γ = 1/2 (trapezoidal
// rule) is unconditionally stable and second-order accurate; other values are accepted for
// studies.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <span>
#include <vector>

#include "fem/model.hpp"

namespace railcosim::fem {

// A sparse symmetric positive definite matrix, factorised once (CHOLMOD, simplicial LDLᵀ:
// no BLAS threads, so the result is bit-for-bit repeatable).
class FactorisedSpd {
public:
    explicit FactorisedSpd(const SparseMatrix& A);
    ~FactorisedSpd();
    FactorisedSpd(const FactorisedSpd&) = delete;
    FactorisedSpd& operator=(const FactorisedSpd&) = delete;
    // x = A⁻¹ b. x and b may not alias.
    void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const;
    Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const;
    // Factorise a new matrix of the same size in place of the old one. With the same sparsity
    // pattern (compared exactly) the fill-reducing ordering and symbolic analysis are reused,
    // which is a third of the work; the factor is the one a new FactorisedSpd(A) would compute,
    // to the bit. With another pattern it analyses afresh.
    void refactorise(const SparseMatrix& A);
    int size() const { return n_; }
    long factor_nonzeros() const;  // nnz(L), for the benchmark
    long analyses() const;         // symbolic analyses done so far (1 + refactorise() calls with a new pattern)

private:
    void factorise(const SparseMatrix& A, bool reuse_analysis);
    struct Impl;
    std::unique_ptr<Impl> impl_;
    int n_;
};

struct FeState {
    double t = 0.0;
    Eigen::VectorXd d, v, a;  // free DOFs
    void resize(int n) { d.setZero(n); v.setZero(n); a.setZero(n); }
};

// Half-open DOF index range [first, last).
struct IndexRange { int first, last; };

// Lifetime of implementations: the FeSystem they are built on must outlive them.
class SecondOrderIntegrator {
public:
    virtual ~SecondOrderIntegrator() = default;
    virtual double dt() const = 0;
    virtual bool needs_previous_nonlinear_force() const = 0;
    virtual void predict(const FeState& s, const Eigen::VectorXd* f_nl_prev = nullptr) = 0;
    virtual double nonlinear_weight() const = 0;
    virtual void solve_base(FeState& trial) = 0;
    virtual void solve(const Eigen::VectorXd& f_nl, FeState& trial) = 0;
    // x = A⁻¹ b with the effective matrix: the response of the step's acceleration to a load b.
    virtual void apply_inverse(const Eigen::VectorXd& b, Eigen::VectorXd& x) = 0;
    // trial.a[dofs[i]] = a[i], and d, v there from it; returns max |Δd| over those DOFs (the change
    // of the trial displacement, NaN-blind as std::max). dofs and a have the same size.
    virtual double update_at(std::span<const int> dofs, std::span<const double> a, FeState& trial) const = 0;
    // d and v of `trial` from its acceleration over each range (disjoint).
    virtual void complete(std::span<const IndexRange> ranges, FeState& trial) const = 0;
    virtual double next_time() const = 0;  // end of the step being solved
    virtual long solves() const = 0;       // solves with the factorised matrix since construction
};

// Keeps a reference to sys (its M, C, K and DOF numbering), which it does not own: the FeSystem must
// outlive the Newmark.
class Newmark final : public SecondOrderIntegrator {
public:
    Newmark(const FeSystem& sys, double dt, double beta = 0.25, double gamma = 0.5, double alpha = 0.0);
    // Hilber–Hughes–Taylor α method (Hughes, The Finite Element Method, §9.3.3): α ∈ [−1/3, 0],
    // β = (1 − α)²/4, γ = (1 − 2α)/2. Second order, unconditionally stable, with numerical
    // dissipation of the high frequencies growing with |α|; α = 0 is the trapezoidal rule.
    //   M a' + (1+α)(C v' + K d') − α(C v + K d) = (1+α) F' − α F
    static Newmark hht(const FeSystem& sys, double dt, double alpha);
    double dt() const override { return dt_; }
    bool needs_previous_nonlinear_force() const override { return alpha_ != 0.0; }
    // Start a step from `s`: store the predictors and the constant part of the right-hand side.
    // With α ≠ 0 the nonlinear forces of the previous step enter it (f_nl_prev, size n; may be
    // null when α = 0).
    void predict(const FeState& s, const Eigen::VectorXd* f_nl_prev = nullptr) override;
    // Weight of the end-of-step nonlinear forces in the right-hand side: 1 + α.
    double nonlinear_weight() const override { return 1.0 + alpha_; }
    double alpha() const { return alpha_; }
    // One trial solve with the nonlinear forces f_nl (size n). Writes t, d, v, a of `trial`.
    void solve(const Eigen::VectorXd& f_nl, FeState& trial) override;
    // The same without nonlinear forces (f_nl = 0).
    void solve_base(FeState& trial) override;
    // x = A⁻¹ b with the effective matrix: the response of the step's acceleration to a load b,
    // for low-rank corrections of the nonlinear forces (a = a_base + Σ A⁻¹ b_j c_j).
    void apply_inverse(const Eigen::VectorXd& b, Eigen::VectorXd& x) override;
    double update_at(std::span<const int> dofs, std::span<const double> a, FeState& trial) const override;
    void complete(std::span<const IndexRange> ranges, FeState& trial) const override;
    // d, v and t of `trial` from its acceleration (Eq. 11.7–11.8).
    void complete(FeState& trial) const;
    double next_time() const override { return t_next_; }  // end of the step being solved
    double beta_dt2() const { return beta_ * dt_ * dt_; }
    double gamma_dt() const { return gamma_ * dt_; }
    const Eigen::VectorXd& predicted_d() const { return d_pred_; }
    const Eigen::VectorXd& predicted_v() const { return v_pred_; }
    // Number of solves with the factorised matrix since construction.
    long solves() const override { return solves_; }
    // Opt-in (the track, TrackSubsystem): K and C kept as one lower triangle on the union of their
    // patterns, and predict's two products f_const − K d̃ − C ṽ done in one pass over it (one index
    // stream, one pass over the result). The sums are taken in another order than the two
    // products', so the round-off differs: the catenary keeps the two products (its results stay
    // bit-identical). Trapezoidal rule and Newmark only (α = 0; HHT keeps the two products).
    void fuse_products();

private:
    const FeSystem& sys_;
    double dt_, beta_, gamma_, alpha_;
    FactorisedSpd A_;
    SparseMatrix K_lower_, C_lower_;  // lower triangles of the symmetric K and C
    std::vector<int> kc_outer_, kc_inner_;   // fuse_products(): the union pattern (compressed columns)
    std::vector<double> kc_k_, kc_c_;        // K and C on it (zero where one has no entry)
    bool fused_ = false;
    Eigen::VectorXd d_pred_, v_pred_, rhs0_, rhs_;
    double t_next_ = 0.0;
    long solves_ = 0;
};

}  // namespace railcosim::fem
