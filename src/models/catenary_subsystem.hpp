// The catenary as the FE subsystem of the time loop (sim/fe_subsystem.hpp, docs/architecture.md):
// it owns the assembled structure, its Newmark (or HHT-α) integrator with the factorised matrix,
// its nonlinear elements (the slack droppers, thesis Eq. 5.10) and the influence columns through
// which the nonlinear and the interface loads enter each step exactly (models/influence.hpp).
// Nothing in it is specific to a catenary but its messages: a track structure with the same
// elements would be the same subsystem.
//
// The integrator is behind fem::SecondOrderIntegrator (fem/solver.hpp): this class does not know
// its update rules, only the low-rank sums of the accelerations and the HHT-style weight of the
// end-of-step nonlinear forces that the contract gives.
//
// Convergence of a step's iteration: end_iteration returns the largest change of the trial
// displacement at every DOF a nonlinear force acts on or reads (the droppers' and the watched
// DOFs of the couplings); the forces are exact low-rank corrections of one base solve per step.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fem/modal_integrator.hpp"
#include "fem/model.hpp"
#include "fem/nonlinear.hpp"
#include "fem/solver.hpp"
#include "models/influence.hpp"
#include "sim/fe_subsystem.hpp"

namespace railcosim::models {

struct CatenaryStepping {
    double dt_s = 0.0;
    bool hht = false;           // HHT-α instead of the trapezoidal rule (numerical dissipation, studies only)
    double hht_alpha = 0.0;
    bool verify_low_rank = false;  // a full re-solve per step to measure the low-rank error (tests)
    // Modal superposition instead of the direct solve (fem/modal_integrator.hpp, docs/modal-solver.md):
    // modes below modal_cutoff_hz (> 0 with modal), cached in mode_cache_dir ("" = no cache).
    bool modal = false;
    double modal_cutoff_hz = 0.0;
    double modal_basis_cutoff_hz = 0.0;  // > modal_cutoff_hz: the modes computed (cached) up to it, truncated
    std::string mode_cache_dir;
};

// What the modal solver's set-up did (summary.json "modal", `run -v`, the benchmark).
struct ModalInfo {
    int modes = 0;
    double highest_hz = 0.0, cutoff_hz = 0.0;
    double basis_cutoff_hz = 0.0;  // the modes obtained up to it (above cutoff_hz: a shared basis, truncated)
    double seconds = 0.0;        // computing the modes, wall (fem::ModalBasis::seconds; 0 when read from the cache)
    double compute_cpu_s = 0.0;  // computing the modes, the process's CPU, every thread (0 when read from the cache)
    // Obtaining the modes: the cache file read and checked, or the modes computed and stored (wall, CPU).
    double obtain_wall_s = 0.0, obtain_cpu_s = 0.0;
    // The stepper's set-up after that (the factorisation of K, Φᵀ f_s, the dropper rows G: n·m work).
    double setup_wall_s = 0.0, setup_cpu_s = 0.0;
    bool from_cache = false;
    std::string cache_path, cache_rejected;
    std::uint64_t cache_key = 0;  // fem::mode_cache_key: the hash of K, M and the mode options
    double basis_bytes = 0.0;    // Φ and ω
    int windows = 0, fallback_windows = 0, threads = 0;  // of the computation (0 when read from the cache)
    long operations = 0;
};

class CatenarySubsystem final : public sim::FeSubsystem {
public:
    // Assembles the structure of `model` (which must outlive this object; the contact wires of a
    // coupling keep references to system(), so this object must outlive them). `where` names the run's
    // position for messages ("pantograph at s = 12.30 m").
    CatenarySubsystem(const fem::FeModel& model, std::function<std::string()> where);
    const fem::FeModel& model() const { return model_; }
    const fem::FeSystem& system() const { return sys_; }
    const fem::SlackBars& slack() const { return slack_; }
    // Factorise the step's matrix and start from displacement d0 at rest, t = 0. `columns`: the
    // influence columns kept (more are added when a step needs them).
    void start(const Eigen::VectorXd& d0, const CatenaryStepping& stepping, int columns);

    double time_s() const override { return state_.t; }
    double next_time_s() const override { return modal_ ? modal_->next_time() : stepper_->nm.next_time(); }
    const fem::FeState& state() const override { return state_; }
    const fem::FeState& trial() const override { return cur_; }
    void begin_step(long step) override;
    void begin_iteration() override;
    void watch(std::span<const int> dofs) override;
    void update_trial() override;
    void add_load(int dof, double value) override { wanted_.emplace_back(dof, value); }
    double end_iteration() override;
    void end_step(bool converged, sim::RunStatus& status) override;
    void commit() override;
    void finish(sim::RunStatus&) override {}

    long solves() const { return modal_ ? modal_->solves() : stepper_ ? stepper_->nm.solves() : 0; }
    long influence_columns() const { return modal_ ? modal_->columns() : stepper_ ? stepper_->influence.computed() : 0; }
    // Modal solver only: DOFs whose committed state is kept current every step (the recorders'
    // support DOFs; their displacement only, which is all the recorders read there), and every how
    // many steps the whole state is (the recorders' catenary frames;
    // 0 = only at the end). The direct solver keeps every DOF current anyway.
    void keep_current(std::span<const int> dofs);
    void full_state_every(long steps) { full_every_ = steps; }
    const ModalInfo& modal_info() const { return modal_info_; }
    double low_rank_error() const { return low_rank_error_; }

private:
    // The integrator and its influence columns, made by start() (after the static start, so that
    // the static factorisation is gone before this one is made).
    struct Stepper {
        std::unique_ptr<fem::SecondOrderIntegrator> integrator;
        fem::SecondOrderIntegrator& nm;
        InfluenceColumns influence;
        Stepper(const fem::FeSystem& sys, const fem::SlackBars& slack, const CatenaryStepping& s, int columns);
    };
    double refresh();
    void sort_interest(std::size_t sorted_end);
    void nonlinear_force(Eigen::VectorXd& f) const;

    const fem::FeModel& model_;
    const fem::FeSystem sys_;
    const fem::SlackBars slack_;
    std::function<std::string()> where_;
    std::optional<Stepper> stepper_;
    bool verify_low_rank_ = false;
    double w_nl_ = 1.0;
    int n_ = 0;
    long step_ = 0;
    bool refetch_ = false;  // the first iteration of a step re-fetches the active columns' slots
    // DOFs read by the nonlinear forces: every dropper's, plus those the couplings watch (added per
    // iteration). `mark` deduplicates with a generation counter.
    std::vector<int> bar_dofs_, interest_;
    std::size_t sorted_end_ = 0;  // interest_ is sorted up to here
    std::vector<long> mark_;
    long generation_ = 0;
    struct Active { int key; int slot; double coef; };
    std::vector<Active> active_;                  // nonlinear force coefficients c_j, kept from step to step
    std::vector<std::pair<int, double>> wanted_;  // (key, coefficient) evaluated at the current trial state
    std::vector<int> col_slots_;                  // active columns and coefficients, for the final assembly
    std::vector<double> coefs_;
    std::vector<InfluenceColumns::Range> spans_;  // the union of their ranges
    std::vector<double> acc_;
    Eigen::VectorXd a0_, f_nl_prev_;
    fem::FeState state_, cur_;
    fem::FeState full_;  // verify_low_rank: the full re-solve of the step
    Eigen::VectorXd f_full_;
    double low_rank_error_ = 0.0;
    // The modal solver (docs/modal-solver.md): its stepper, the DOFs kept current, the bars' last
    // elongations (for the convergence test) and whether this step's state is whole.
    void start_modal(const Eigen::VectorXd& d0, const CatenaryStepping& stepping, int columns);
    double refresh_modal();
    std::unique_ptr<fem::ModalStepper> modal_;
    ModalInfo modal_info_;
    std::vector<int> kept_;
    std::vector<double> elong_;
    std::vector<std::pair<int, double>> loads_;
    long full_every_ = 0;
    bool full_now_ = false;
    double step_t0_ = -1.0;  // the profile's start of the current step (fem::ModalStepProfile)
public:
    // The modal step's profile (RAILCOSIM_MODAL_PROFILE=1; nullptr with the direct solver).
    fem::ModalStepProfile* modal_profile() { return modal_ ? &modal_->profile() : nullptr; }
};

}  // namespace railcosim::models
