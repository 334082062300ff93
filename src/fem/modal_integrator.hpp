// The catenary's time step on a modal basis (issue 19; docs/modal-solver.md): modal superposition of
// the linear structure (all droppers taut, no contact), a static residual-flexibility correction
// for the truncated modes, and the nonlinear forces (contact, slack droppers) treated exactly within
// each step by the same low-rank sums as the direct solver (models/influence.hpp).
//
// Displacement (Craig & Kurdila, Fundamentals of Structural Dynamics, §14.5, the mode-acceleration
// / residual-flexibility form):
//     d(t) = d0 + Φ q(t) + R (f(t) − f_s),     R = K⁻¹ − Φ Ω⁻² Φᵀ,
// d0 the static start (K d0 = f_const + f_s, f_s the start's contact and slack forces, found as
// K d0 − f_const), f(t) = Σ_j b_j c_j the step's nonlinear and interface loads, q the modal
// coordinates with q(0) = q̇(0) = 0:
//     q̈ + C_q q̇ + Ω² q = Φᵀ (f(t) − f_s).
// R b_j is exact: K⁻¹ b_j from the factorised K, minus the retained modes' part; so the static
// stiffness the pantograph meets at a contact DOF is K's, whatever the cut-off. Its inertia and
// damping (of the modes above the cut-off) are neglected: they are what the truncation drops.
//
// Time integration: the same Newmark rule as the direct solver (β = 1/4, γ = 1/2) on q, at the same
// step. Not the exact (exponential) integration of each mode: with every mode retained this step
// is the direct solver's step to round-off (Newmark commutes with the modal transformation), so the
// difference between the two solvers is the truncation alone, which is what the accuracy study
// measures; and the nonlinear forces are sampled at the step's end as in the direct solver.
//
// Damping: C = C_R + C_S, C_S the discrete dampers (FeModel::springs: the absorbing terminations),
// C_R the Rayleigh damping of beams and bars. C_S acts on a few DOFs and is kept exactly, as a
// low-rank term Ψ C_SS Ψᵀ (Ψ = Φ at those DOFs; Woodbury in the solve). C_R is diagonalised:
// C_q,R = diag(φ_iᵀ C_R φ_i), the classical modal-damping assumption (exact when C_R = αM + βK on
// the whole structure; the lumped masses and support springs make it approximate, by less than
// the Rayleigh damping itself, a fraction of a per cent of critical at these frequencies).
//
// Cost per step: O(m (r + w + b)) for m modes, r damper DOFs, w watched DOFs (the contact
// windows and the kept DOFs) and b droppers (their elongations G q, G = gᵀ Φ); nothing of size n,
// except a new load DOF's K⁻¹ column (one solve when the contact reaches a new element, cached),
// and the full state when asked for (full_state: n·m).
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "fem/modal.hpp"
#include "fem/model.hpp"
#include "fem/nonlinear.hpp"
#include "fem/solver.hpp"

namespace railcosim::fem {

// Where a modal run's step time goes (docs/modal-solver.md, "Profile of the step at the default"):
// with RAILCOSIM_MODAL_PROFILE=1 in the environment, the thread CPU time of each item summed over
// the run (clock_gettime(CLOCK_THREAD_CPUTIME_ID) around each item, about 0.2 µs a reading; a dozen
// readings per step), printed by the run at its end. Off (the default): one branch per item.
struct ModalStepProfile {
    enum Item {
        Predictor,    // q̃, q̃̇, the modal rhs and the step's base [d, v, a]: O(m)
        Dampers,      // the discrete dampers' terms Ψ C_SS Ψᵀ ṽ and the Woodbury correction: O(m r)
        WatchedRows,  // the watched (contact-window) DOFs' trial d, v, a: base rows (once a step) and column sums
        SupportRows,  // the kept DOFs' (supports') displacement: base rows and column sums
        DropperRows,  // the droppers' elongations: G q (once a step, b × m) and the column sums
        Slack,        // the slack solve (set_loads_with_slack without its new columns)
        Columns,      // new load columns: a K solve (n), Φᵀ b, A_q⁻¹, the bars' row per column (b × m)
        Update,       // the end of step: q̈ = q̈0 + Σ c_j z_j, then q, q̇: O(m)
        Recording,    // the recorders (uplift, pantograph channels, catenary frames)
        Step,         // the whole step, from one step's start to the next (everything, these included)
        Count
    };
    bool on = false;
    double seconds[Count] = {};
    long steps = 0;
    static double now();  // thread CPU time, s
    // Adds the time since its construction to `item` (nothing when the profile is off).
    class Scope {
    public:
        Scope(ModalStepProfile& p, Item item) : p_(p.on ? &p : nullptr), item_(item), t0_(p_ ? now() : 0.0) {}
        ~Scope() { if (p_) p_->seconds[item_] += now() - t0_; }
        Scope(const Scope&) = delete;
        Scope& operator=(const Scope&) = delete;
    private:
        ModalStepProfile* p_;
        Item item_;
        double t0_;
    };
    std::string table(int modes) const;  // µs per step per item, and the share of the step
};

class ModalStepper {
public:
    // model: for the split of C (its springs' dampers); sys, bars must outlive this object.
    ModalStepper(const FeModel& model, const FeSystem& sys, const SlackBars& bars, ModalBasis basis, double dt,
                 const Eigen::VectorXd& d0, int column_capacity);
    int modes() const { return m_; }
    double dt() const { return dt_; }
    double next_time() const { return t_next_; }
    long solves() const { return solves_; }       // solves with the factorised K (residual columns)
    long columns() const { return columns_; }      // load columns computed

    // Start a step from the committed modal state: predictor and the step without nonlinear force.
    void predict(double t);
    // Keys as InfluenceColumns: a DOF in [0, n) or n + k for tension-only bar k.
    // Trial d and v at DOF k from the current coefficients (the base part computed once per step).
    // Not the acceleration: no coupling reads it, and the catenary frames take the full state
    // (the step's profile, docs/modal-solver.md "minfo": a third of these rows' multiply-adds).
    void trial_at(int k, double& d, double& v);
    // The trial displacement alone at DOF k (a third of trial_at's base work): for DOFs that are
    // only recorded (the supports' uplift), not read by a force.
    double displacement_at(int k);
    // Bar k's elongation gᵀ u at the trial, from the current coefficients.
    double elongation(std::size_t bar);
    // The step's load coefficients (key, c), replacing the previous ones.
    void set_loads(std::span<const std::pair<int, double>> loads, long step);
    // The same with the droppers' slack solved exactly for the given interface loads (DOF keys):
    // the slack set S and its compensations c_S from (I − (1−r) k H_SS) c_S = (1−r)(N0 + k e_c),
    // H the bars' elongation per unit compensation, e_c their elongations under the interface loads;
    // S updated until it repeats (at most max_passes). A fixed-point iteration on the slack (as
    // the direct solver does) does not converge here: the residual flexibility is static, and a
    // dropper's own static flexibility times its stiffness is close to 1, where in the direct
    // step the inertia makes it small. Returns the number of slack bars.
    int set_loads_with_slack(std::span<const std::pair<int, double>> interface, long step, int max_passes = 20);
    // End of step: q̈ = q̈0 + Σ z_j c_j, then q, q̇; false if not finite.
    bool complete();
    void commit() { q_ = q1_; qd_ = qd1_; qdd_ = qdd1_; }
    // The full trial state (n·m): d, v, a of every DOF (frames, the last state).
    void full_state(FeState& s) const;
    const Eigen::VectorXd& q() const { return q_; }
    ModalStepProfile& profile() { return profile_; }

private:
    struct Column {
        int key = -1;
        long last_used = -1;
        std::vector<std::pair<int, double>> load;  // b_j: (DOF, value)
        Eigen::VectorXd z, w;     // A_q⁻¹ Φᵀ b_j; βΔt² z − Ω⁻² Φᵀ b_j
        Eigen::VectorXd kinv;     // K⁻¹ b_j (n)
        Eigen::VectorXd bar;      // elongation of each bar per unit c_j (residual and modal)
        std::unordered_map<int, Eigen::Vector3d> at;  // (d, v, a) per unit c_j at a DOF
    };
    int column(int key, long step);
    const Eigen::Vector3d& column_at(Column& c, int k);
    void solve_modal(const Eigen::VectorXd& rhs, Eigen::VectorXd& x) const;  // A_q x = rhs (Woodbury)

    const FeSystem& sys_;
    const SlackBars& bars_;
    int n_, m_;
    double dt_, beta_ = 0.25, gamma_ = 0.5;
    Eigen::MatrixXd phit_;        // Φᵀ (m × n): column k = the modes at DOF k
    Eigen::VectorXd omega2_, c_modal_, diag_;  // ω², φᵢᵀ C_R φᵢ, diagonal of A_q
    // Discrete dampers: DOFs S, Ψ = Φᵀ restricted to S (m × r), C_SS, and the Woodbury pieces.
    std::vector<int> damper_dofs_;
    Eigen::MatrixXd psi_, c_ss_, y_, w_;
    Eigen::MatrixXd gt_;          // Gᵀ, m × bars: gᵀ Φ at each bar's DOFs (column b = bar b, contiguous)
    Eigen::VectorXd p_s_;         // Φᵀ f_s
    Eigen::VectorXd base_;        // d0 − R f_s (n)
    Eigen::VectorXd bar_base_;    // gᵀ base at each bar
    std::unique_ptr<FactorisedSpd> K_;
    // State and step.
    Eigen::VectorXd q_, qd_, qdd_, q1_, qd1_, qdd1_;
    Eigen::VectorXd dp_, vp_, rhs_, a0_, tmp_, tmp_r_;
    Eigen::Matrix<double, Eigen::Dynamic, 3> end0_;  // [d, v, a] of the step's base part
    Eigen::VectorXd bar0_;        // bar elongations of the step's base part
    std::vector<Eigen::Vector2d> dof0_;   // base d, v per DOF, valid when dof_step_ == step_id_
    std::vector<long> dof_step_;
    std::vector<double> dofd0_;           // base d alone per DOF (displacement_at), valid when dofd_step_ == step_id_
    std::vector<long> dofd_step_;
    long step_id_ = 0;
    bool bars0_valid_ = false;
    double t_next_ = 0.0;
    // Columns and the step's coefficients.
    std::vector<Column> cols_;
    std::vector<int> slot_of_key_;
    struct Active { int slot; double coef; };
    std::vector<Active> active_;
    int capacity_;
    long solves_ = 0, columns_ = 0;
    ModalStepProfile profile_;
};

}  // namespace railcosim::fem
