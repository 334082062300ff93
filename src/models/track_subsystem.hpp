// The flexible track as the FE subsystem of the time loop (sim/fe_subsystem.hpp,
// docs/architecture.md; thesis §17.5 Eq. 17.3–17.7, §18.3.3): it owns the assembled track, its
// Newmark (or HHT-α) integrator with the factorised effective matrix, and takes the interface loads
// at moving points (models/rail_point.hpp gives their consistent nodal loads).
//
// The track is linear (thesis §18.3.3: all matrices constant): within a step the acceleration is
//     a = a0 + w A⁻¹ f_ext,
// a0 the step without interface loads (one solve in begin_step), f_ext the loads the couplings add
// in the iteration, w the integrator's weight of end-of-step loads (1 for Newmark). Each iteration
// with new loads costs one solve with the factorised matrix and completes the whole trial state, so
// update_trial has nothing to do and trial() is always the full trial state; an iteration whose
// loads are exactly those of the trial (the converged last one) costs nothing.
// [The catenary's influence columns are an option here (TrackStepping::influence_iterations), off:
// measured dearer on the track (1.06 new columns per exchange at 10 rail nodes per metre, each
// 43 % of the DOFs wide above the 2⁻¹⁰⁰ cut, so assembling the trial costs about two solves;
// docs/vehicle-track.md "The track's step"). A full solve per iteration is the default.]
//
// Convergence: end_iteration returns the largest change of the trial displacement at the watched
// DOFs since the previous iteration (the first iteration of a step: since the load-free a0 state;
// with lazy_base, where a0 is not solved, since the trial the last commit left, the state committed
// before the latest one; in motion that change is far above the tolerance).
//
// Moving active section (TrackStepping::active_margin_m > 0; docs/vehicle-track.md): only the DOFs
// whose node lies within [s_lo − margin, s_hi + margin + hysteresis] are integrated, s_lo..s_hi the
// arc positions of the loaded rail DOFs; the others are held at their state (the track ahead of
// the vehicle at rest in its static state under gravity, which is a rest state of the Newmark
// step; the track behind, where the vehicle left it, with v = a = 0). The active DOFs' equations
// are the full track's with the held DOFs as prescribed displacements (their coupling terms
// K_ao d_o moved to the load), so the section's Newmark step is the full one with those DOFs
// clamped. When the loads come within `margin` of the section's end (or start) the section is
// moved: new section, its matrices extracted from the full ones, factorised afresh. [A: the held
// track is not exactly at rest — the implicit step couples every DOF, and a wave ahead of the
// vehicle is reflected at the section's clamped end; the error against the full track is
// measured in the tests (VehicleTrackCosim.ActiveSectionAgreesWithTheFullTrack).]
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fem/model.hpp"
#include "fem/nonlinear.hpp"
#include "fem/solver.hpp"
#include "models/influence.hpp"
#include "models/track_fe.hpp"
#include "sim/fe_subsystem.hpp"

namespace railcosim::models {

struct TrackStepping {
    double dt_s = 0.0;
    bool hht = false;        // HHT-α instead of the trapezoidal rule (numerical dissipation)
    double hht_alpha = 0.0;
    // Newmark steps per exchange (the loop's step, the exchange interval, is substeps · dt_s): the
    // interface loads of an iteration are held constant over the substeps [A, docs/vehicle-track.md];
    // each iteration with new loads re-integrates the substeps from the committed state (substeps
    // solves). Trapezoidal rule only (hht with substeps > 1 is refused).
    int substeps = 1;
    // Moving active section (header): 0 = the whole track. The loads' initial arc range (the
    // wheels at the start) places the first section.
    double active_margin_m = 0.0;
    double active_hysteresis_m = 10.0;
    double active_from_m = 0.0, active_to_m = 0.0;
    // No load-free solve in begin_step (substeps 1): each iteration with new loads is one full solve
    // A a = r0 + w f, so a step costs one solve per distinct load set instead of one more. The
    // trial is then not the step's until the first end_iteration (a coupling must not read it in
    // its first iteration: WheelRailCoupling does not, it applies the last step's loads).
    bool lazy_base = false;
    // substeps > 1: the coupling gives the loads of the substeps before the last (add_substep_load,
    // in its first iteration of an exchange: the loads predicted for those times at the wheels'
    // interpolated rail points) and only the last substep's loads are iterated (add_load). The
    // first end_iteration integrates the substeps before the last once; every iteration after it
    // costs one solve (the last substep), so an exchange of n substeps costs n − 1 + (iterations)
    // solves instead of n · (iterations). No load-free base (as lazy_base). [docs/vehicle-track.md
    // "Exchange interval"]
    bool given_substep_loads = false;
    // lazy_base (substeps 1, trapezoidal rule): the iterations after a step's first cost no solve.
    // The track is linear, so with the first iteration's full solve A a1 = r0 + w f1 the trial of
    // loads f is a1 + w Σ_j z_j (f − f1)_j, z_j = A⁻¹ e_j the influence column of loaded DOF j
    // (models/influence.hpp: computed once per DOF and section, cached, one solve each). An
    // iteration updates only the watched DOFs (the coupling reads no others); the whole trial is
    // assembled once, in end_step, over the columns' ranges. The same fixed point as a solve per
    // iteration, to round-off. [docs/vehicle-track.md "Cost"]
    bool influence_iterations = false;
    int influence_capacity = 256;  // columns kept (least recently used evicted; grows if a step needs more)
    // The step's K and C products in one pass (fem::Newmark::fuse_products): the same sums in
    // another order (round-off), fewer memory passes. Trapezoidal rule only (ignored under HHT).
    bool fused_products = true;
};

class TrackSubsystem final : public sim::FeSubsystem {
public:
    // Assembles the track of `model`, which must outlive this object (as must this object the
    // RailPoints and couplings built on system()). `where` names the run's position for messages.
    TrackSubsystem(const TrackFeModel& model, std::function<std::string()> where);
    const TrackFeModel& model() const { return model_; }
    const fem::FeSystem& system() const { return sys_; }

    // Static displacement K d = f_const + f_extra (gravity, plus the extra loads; f_extra may be
    // empty for none). Factorises K for the call.
    Eigen::VectorXd static_displacement(const Eigen::VectorXd& f_extra = Eigen::VectorXd()) const;

    // Factorise the step's matrix; start from displacement d0 at rest, t = 0.
    void start(const Eigen::VectorXd& d0, const TrackStepping& stepping);

    double time_s() const override { return state_.t; }
    double next_time_s() const override { return substeps_ == 1 ? nm_->next_time() : state_.t + substeps_ * dt_; }
    const fem::FeState& state() const override { return state_; }
    const fem::FeState& trial() const override { return cur_; }
    void begin_step(long step) override;
    void begin_iteration() override;
    void watch(std::span<const int> dofs) override;
    void update_trial() override {}
    void add_load(int dof, double value) override;
    // A load of substep j (0 … substeps − 2) of the step begun (TrackStepping::given_substep_loads).
    void add_substep_load(int substep, int dof, double value);
    int substeps() const { return substeps_; }
    bool given_substep_loads() const { return given_; }
    double end_iteration() override;
    void end_step(bool converged, sim::RunStatus& status) override;
    void commit() override;
    void finish(sim::RunStatus&) override {}

    long solves() const { return solves_done_ + (nm_ ? nm_->solves() : 0); }
    long active_dofs() const { return nw_; }        // of the current section (the whole track: n)
    long sections_built() const { return sections_; }  // factorisations of a section (1 for the whole track)
    long influence_columns() const { return cols_done_ + (cols_ ? cols_->computed() : 0); }  // solves for columns (in solves())

private:
    const TrackFeModel& model_;
    const fem::FeSystem sys_;
    std::vector<double> dof_s_;  // arc position of each free DOF's node (NaN: not placed, always active)
    // The active section (all DOFs when active_margin_m is 0): its DOFs (free indices of sys_, in
    // order), the map back (−1 outside), its system, and the arc range it covers.
    std::vector<int> act_, w_of_;
    std::unique_ptr<fem::FeSystem> sub_;
    int nw_ = 0;
    bool whole_ = true;
    double margin_ = 0.0, hysteresis_ = 0.0, sec_lo_ = 0.0, sec_hi_ = 0.0;
    double load_lo_ = 0.0, load_hi_ = 0.0;  // arc range of the last step's loaded DOFs
    long sections_ = 0, solves_done_ = 0;
    void place_dofs();
    void build_section(double lo, double hi);  // from state_; the integrator afresh
    void scatter(const fem::FeState& w, fem::FeState& full) const;  // window → full (active DOFs, t)
    fem::FeState ws_, wc_;       // committed and trial state of the section
    Eigen::VectorXd fw_;         // the interface loads on the section
    std::function<std::string()> where_;
    std::unique_ptr<fem::SecondOrderIntegrator> nm_;
    double w_ = 1.0;
    bool hht_ = false;
    double hht_alpha_ = 0.0;
    int substeps_ = 1;
    double dt_ = 0.0;
    void integrate_substeps();  // wc_ from ws_ over the substeps under fw_ (substeps_ > 1), scattered to cur_
    fem::IndexRange all_{0, 0};
    Eigen::VectorXd a0_, f_, z_;
    Eigen::VectorXd f_prev_;            // the committed step's interface loads (HHT-α)
    std::vector<int> loaded_;           // DOFs with a load this iteration (f_ is zero elsewhere)
    std::vector<std::pair<int, double>> solved_;  // the loads cur_ was solved with (DOF, summed value)
    std::vector<int> watched_;
    std::vector<double> watched_d_;     // trial d at the watched DOFs after the previous iteration
    std::vector<char> is_watched_;
    bool had_load_ = false;             // cur_ includes interface loads
    bool lazy_ = false;                 // TrackStepping::lazy_base
    bool given_ = false;                // TrackStepping::given_substep_loads
    bool pre_done_ = false;             // the substeps before the last integrated (given_), wc_ predicted for the last
    std::vector<Eigen::VectorXd> fsub_;          // the section's loads of substeps 0 … substeps − 2 (given_)
    std::vector<std::vector<int>> fsub_loaded_;  // their loaded section DOFs (to clear)
    int section_dof(int dof) const;              // the section's index of a free DOF (NumericalError outside)
    // TrackStepping::influence_iterations: the columns of the section, the base solve of the step
    // (a1_, the section loads f1w_ it was solved with, their DOFs), the iteration's load changes.
    bool influence_ = false;
    bool fused_ = true;
    int influence_capacity_ = 256;
    std::unique_ptr<fem::SlackBars> no_bars_;
    std::unique_ptr<InfluenceColumns> cols_;
    long cols_done_ = 0, step_ = 0;
    bool base_ = false;     // wc_ (or a1_) is this step's solve with f1w_
    bool partial_ = false;  // wc_/cur_ hold a1_ + columns at the watched DOFs only
    Eigen::VectorXd a1_, f1w_;
    std::vector<int> f1_loaded_;                 // section DOFs of f1w_ (to clear)
    std::vector<int> dmark_;                     // section DOF -> index in dlist_ (−1: none)
    std::vector<std::pair<int, double>> dlist_;  // (section DOF, f − f1) of the partial trial
    std::vector<int> dslot_;                     // their column slots
    std::vector<int> wsec_;                      // watched DOFs' section indices
    std::vector<double> wa_;                     // their accelerations
    void influence_iteration();                  // the partial trial of the loads fw_
    void complete_partial();                     // the whole trial from a1_ and dlist_
    fem::FeState state_, cur_;
};

}  // namespace railcosim::models
