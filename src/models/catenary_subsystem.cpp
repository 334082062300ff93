#include "models/catenary_subsystem.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fmt/format.h>
#include <optional>

#include "core/error.hpp"
#include "fem/modal_cache.hpp"
#include "fem/model.hpp"

namespace railcosim::models {
namespace {

// Entries of x with |x| > limit or not finite (the comparison is false for NaN): a counting loop,
// which the compiler vectorises.
long count_beyond(const Eigen::VectorXd& x, double limit) {
    const double* __restrict p = x.data();
    long count = 0;
    for (Eigen::Index i = 0; i < x.size(); ++i) count += !(std::abs(p[i]) <= limit);
    return count;
}

}  // namespace

CatenarySubsystem::Stepper::Stepper(const fem::FeSystem& sys, const fem::SlackBars& slack, const CatenaryStepping& s,
                                    int columns)
    // Newmark's trapezoidal rule by default; HHT-α on request (numerical dissipation, studies only).
    : integrator(new fem::Newmark(s.hht ? fem::Newmark::hht(sys, s.dt_s, s.hht_alpha) : fem::Newmark(sys, s.dt_s))),
      nm(*integrator), influence(nm, slack, sys.n, columns) {}

CatenarySubsystem::CatenarySubsystem(const fem::FeModel& model, std::function<std::string()> where)
    : model_(model), sys_(fem::assemble(model)), slack_(model, sys_), where_(std::move(where)) {}

void CatenarySubsystem::start(const Eigen::VectorXd& d0, const CatenaryStepping& stepping, int columns) {
    if (stepping.modal) {
        start_modal(d0, stepping, columns);
        return;
    }
    stepper_.emplace(sys_, slack_, stepping, columns);
    verify_low_rank_ = stepping.verify_low_rank;
    const fem::SecondOrderIntegrator& nm = stepper_->nm;
    w_nl_ = nm.nonlinear_weight();  // 1 for Newmark, 1 + α for HHT
    n_ = sys_.n;
    const int n = n_;
    mark_.assign(static_cast<std::size_t>(n), -1);
    for (std::size_t b = 0; b < slack_.size(); ++b)
        for (int a : slack_.dofs(b))
            if (a >= 0 && mark_[static_cast<std::size_t>(a)] != -2) { mark_[static_cast<std::size_t>(a)] = -2; bar_dofs_.push_back(a); }
    std::sort(bar_dofs_.begin(), bar_dofs_.end());
    a0_.resize(n);
    f_nl_prev_ = Eigen::VectorXd::Zero(n);
    state_.resize(n);
    state_.d = d0;
    cur_ = state_;
}

void CatenarySubsystem::begin_step(long step) {
    if (modal_) {
        step_ = step;
        fem::ModalStepProfile& prof = modal_->profile();
        if (prof.on) {  // the whole step: from this step's start to the next's
            const double now = fem::ModalStepProfile::now();
            if (step_t0_ >= 0.0) prof.seconds[fem::ModalStepProfile::Step] += now - step_t0_;
            step_t0_ = now;
        }
        modal_->predict(state_.t);
        full_now_ = full_every_ > 0 && step % full_every_ == 0;
        return;
    }
    fem::SecondOrderIntegrator& nm = stepper_->nm;
    step_ = step;
    if (nm.needs_previous_nonlinear_force()) {
        // HHT needs the previous step's nonlinear forces: Σ b_j c_j of the committed coefficients.
        nonlinear_force(f_nl_prev_);
        nm.predict(state_, &f_nl_prev_);
    } else {
        nm.predict(state_);
    }
    nm.solve_base(cur_);  // the linear part: a0, with no nonlinear force
    a0_ = cur_.a;
    refetch_ = true;
}

void CatenarySubsystem::begin_iteration() {
    if (modal_) {
        ++generation_;
        interest_.clear();  // the kept DOFs are refreshed apart (d only), unless watched
        wanted_.clear();
        return;
    }
    if (refetch_) {
        // After the leading subsystems' step: a slot may have been reused.
        for (Active& c : active_) c.slot = stepper_->influence.slot(c.key, step_);
        refetch_ = false;
    }
    ++generation_;
    interest_.assign(bar_dofs_.begin(), bar_dofs_.end());
    sorted_end_ = bar_dofs_.size();
    wanted_.clear();
}

void CatenarySubsystem::watch(std::span<const int> dofs) {
    if (modal_) {
        for (int a : dofs)
            if (a >= 0 && mark_[static_cast<std::size_t>(a)] != generation_) {
                mark_[static_cast<std::size_t>(a)] = generation_;
                interest_.push_back(a);
            }
        return;
    }
    for (int a : dofs)
        if (a >= 0 && mark_[static_cast<std::size_t>(a)] != -2 && mark_[static_cast<std::size_t>(a)] != generation_) {
            mark_[static_cast<std::size_t>(a)] = generation_;
            interest_.push_back(a);
        }
}

// Keep `interest` sorted: its entries from `sorted_end` on were appended by watch (the dropper
// DOFs before them are sorted once, in start).
void CatenarySubsystem::sort_interest(std::size_t sorted_end) {
    const auto mid = interest_.begin() + static_cast<std::ptrdiff_t>(sorted_end);
    std::sort(mid, interest_.end());
    std::inplace_merge(interest_.begin(), mid, interest_.end());
}

void CatenarySubsystem::update_trial() {
    if (modal_) {
        refresh_modal();
        return;
    }
    sort_interest(sorted_end_);
    sorted_end_ = interest_.size();
    refresh();
}

// Trial state at the interest DOFs from a0 and the current coefficients (the integrator makes d
// and v from a); returns max |Δd| there.
// Column by column over the sorted interest DOFs, for memory locality.
double CatenarySubsystem::refresh() {
    const InfluenceColumns& influence = stepper_->influence;
    const double w_nl = w_nl_;
    acc_.resize(interest_.size());
    for (std::size_t i = 0; i < interest_.size(); ++i) acc_[i] = a0_[interest_[i]];
    for (const Active& c : active_) {
        if (c.coef == 0.0) continue;
        const double* z = influence.column(c.slot).data();
        const double cw = c.coef * w_nl;
        // Only the interest DOFs inside the column's ranges: it is zero elsewhere.
        auto from = interest_.begin();
        for (const InfluenceColumns::Range& r : influence.ranges(c.slot)) {
            from = std::lower_bound(from, interest_.end(), r.first);
            for (; from != interest_.end() && *from < r.last; ++from) {
                const auto i = static_cast<std::size_t>(from - interest_.begin());
                acc_[i] += z[*from] * cw;
            }
        }
    }
    return stepper_->nm.update_at(interest_, acc_, cur_);
}

// Σ b_j c_j of the active coefficients: the nonlinear force vector on the free DOFs.
void CatenarySubsystem::nonlinear_force(Eigen::VectorXd& f) const {
    const int n = n_;
    f.setZero(n);
    for (const Active& c : active_) {
        if (c.key < n) {
            f[c.key] += c.coef;
        } else {
            const auto b = static_cast<std::size_t>(c.key - n);
            for (int k = 0; k < 6; ++k)
                if (slack_.dofs(b)[static_cast<std::size_t>(k)] >= 0)
                    f[slack_.dofs(b)[static_cast<std::size_t>(k)]] += c.coef * slack_.direction(b)[k];
        }
    }
}

double CatenarySubsystem::end_iteration() {
    const int n = n_;
    if (modal_) {
        // The interface loads summed per DOF, then the droppers' slack solved exactly for them
        // (Eq. 5.10; fem::ModalStepper::set_loads_with_slack says why not by fixed point).
        std::sort(wanted_.begin(), wanted_.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
        loads_.clear();
        for (const auto& [key, value] : wanted_) {
            if (!loads_.empty() && loads_.back().first == key) loads_.back().second += value;
            else loads_.emplace_back(key, value);
        }
        modal_->set_loads_with_slack(loads_, step_);
        return refresh_modal();
    }
    for (std::size_t b = 0; b < slack_.size(); ++b) {
        const double comp = slack_.compensation(b, cur_.d);
        if (comp != 0.0) wanted_.emplace_back(n + static_cast<int>(b), comp);
    }
    // New coefficients: zero for forces that vanished, summed where the interface loads share a DOF.
    for (Active& c : active_) c.coef = 0.0;
    for (const auto& [key, value] : wanted_) {
        auto itc = std::find_if(active_.begin(), active_.end(), [&](const Active& c) { return c.key == key; });
        if (itc == active_.end()) {
            active_.push_back({key, stepper_->influence.slot(key, step_), 0.0});
            itc = active_.end() - 1;
        }
        itc->coef += value;
    }
    return refresh();
}

void CatenarySubsystem::end_step(bool, sim::RunStatus& status) {
    if (modal_) {
        bool diverged = !modal_->complete();
        if (full_now_ && !diverged) {
            modal_->full_state(cur_);
            diverged = count_beyond(cur_.d, 10.0) > 0;
        }
        for (int k : interest_) diverged = diverged || !(std::abs(cur_.d[k]) <= 10.0);
        for (int k : kept_) diverged = diverged || !(std::abs(cur_.d[k]) <= 10.0);
        cur_.t = modal_->next_time();
        if (diverged)
            status.stop_reason = fmt::format(
                "the catenary state diverged at t = {:.4f} s ({}): displacements are not finite "
                "or exceed 10 m. Try a smaller time step, check the tensions and the contact stiffness",
                cur_.t, where_());
        return;
    }
    fem::SecondOrderIntegrator& nm = stepper_->nm;
    const InfluenceColumns& influence = stepper_->influence;
    const double w_nl = w_nl_;
    // Assemble the full state once: a = a0 + Σ z_j c_j, then d and v by the integrator,
    // watching for divergence; then drop the forces that are gone. The pass covers the ranges
    // of every column of the step, those whose force vanished included: refresh may have
    // written their DOFs in an earlier iteration, and they must return to the a0 state.
    spans_.clear();
    for (const Active& c : active_)
        for (const InfluenceColumns::Range& r : influence.ranges(c.slot)) spans_.push_back(r);
    std::erase_if(active_, [](const Active& c) { return c.coef == 0.0; });
    col_slots_.clear();
    coefs_.clear();
    for (const Active& c : active_) {
        col_slots_.push_back(c.slot);
        coefs_.push_back(c.coef);
    }
    bool diverged = false;
    {
        // The state outside the step's columns' ranges is already the step's: solve_base
        // completed d and v from a0 there, and the columns are zero there. Inside, the
        // acceleration is a0 + Σ z_j c_j, summed column by column in the order of `active` (the
        // order of refresh, so the interest DOFs get the same bits), then d and v.
        std::sort(spans_.begin(), spans_.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
        std::size_t kept = 0;  // merge overlapping ranges into disjoint ones
        for (const InfluenceColumns::Range& r : spans_) {
            if (kept > 0 && r.first <= spans_[kept - 1].last) {
                spans_[kept - 1].last = std::max(spans_[kept - 1].last, r.last);
            } else {
                spans_[kept++] = r;
            }
        }
        spans_.resize(kept);
        double* __restrict ca = cur_.a.data();
        const double* __restrict pa = a0_.data();
        for (const InfluenceColumns::Range& r : spans_) std::copy(pa + r.first, pa + r.last, ca + r.first);
        for (std::size_t j = 0; j < col_slots_.size(); ++j) {
            const double* __restrict z = influence.column(col_slots_[j]).data();
            const double cj = coefs_[j] * w_nl;
            for (const InfluenceColumns::Range& r : influence.ranges(col_slots_[j]))
                for (int i = r.first; i < r.last; ++i) ca[i] += cj * z[i];
        }
        nm.complete(spans_, cur_);  // then d and v (Eq. 11.7–11.8)
        diverged = count_beyond(cur_.d, 10.0) > 0;
    }
    cur_.t = nm.next_time();
    if (verify_low_rank_ && !diverged) {
        nonlinear_force(f_full_);
        nm.solve(f_full_, full_);  // a = A⁻¹(r0 + w Σ b_j c_j), one full solve (thesis §5.3)
        const double scale = full_.a.cwiseAbs().maxCoeff();
        const double err = (full_.a - cur_.a).cwiseAbs().maxCoeff() / (scale > 0.0 ? scale : 1.0);
        low_rank_error_ = std::max(low_rank_error_, std::isfinite(err) ? err : 1.0);
    }
    if (diverged)
        status.stop_reason = fmt::format(
            "the catenary state diverged at t = {:.4f} s ({}): displacements are not finite "
            "or exceed 10 m. Try a smaller time step, check the tensions and the contact stiffness",
            cur_.t, where_());
}

void CatenarySubsystem::commit() {
    if (!modal_) {
        std::swap(state_, cur_);
        return;
    }
    // Modal: the trial is current at the DOFs refreshed in the last iteration (all of them on a
    // full-state step); only those are copied.
    if (full_now_) {
        state_ = cur_;
    } else {
        for (int k : interest_) {  // d and v: the acceleration is current on the full-state steps only
            state_.d[k] = cur_.d[k];
            state_.v[k] = cur_.v[k];
        }
        for (int k : kept_) state_.d[k] = cur_.d[k];  // d only: the recorders read no more there
        state_.t = cur_.t;
    }
    modal_->commit();
}

void CatenarySubsystem::keep_current(std::span<const int> dofs) {
    for (int a : dofs)
        if (a >= 0 && std::find(kept_.begin(), kept_.end(), a) == kept_.end()) kept_.push_back(a);
}

// The modal solver's set-up: the modes (from the cache or computed), then its stepper.
void CatenarySubsystem::start_modal(const Eigen::VectorXd& d0, const CatenaryStepping& stepping, int columns) {
    RAILCOSIM_CHECK(stepping.modal_cutoff_hz > 0.0, "modal solver: the cut-off frequency must be positive");
    if (stepping.hht || stepping.verify_low_rank)
        throw InputError("", 0, "simulation.solver",
                         "modal: the modal solver integrates with Newmark's trapezoidal rule only (no hht, no verify_low_rank)");
    fem::ModalOptions o;
    o.cutoff_hz = std::max(stepping.modal_cutoff_hz, stepping.modal_basis_cutoff_hz);
    modal_info_.basis_cutoff_hz = o.cutoff_hz;
    modal_info_.cache_key = fem::mode_cache_key(sys_, o);
    // CPU of the process (std::clock: every thread's; nothing else runs during the set-up).
    const auto cpu_now = [] { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; };
    const auto wall_now = [] { return std::chrono::steady_clock::now(); };
    const auto wall_since = [&](auto t0) { return std::chrono::duration<double>(wall_now() - t0).count(); };
    const double cpu0 = cpu_now();
    const auto wall0 = wall_now();
    fem::CachedModes cm = fem::cached_modes(sys_, o, stepping.mode_cache_dir);
    modal_info_.obtain_cpu_s = cpu_now() - cpu0;
    modal_info_.obtain_wall_s = wall_since(wall0);
    modal_info_.windows = cm.basis.windows;
    modal_info_.fallback_windows = cm.basis.fallback_windows;
    modal_info_.threads = cm.from_cache ? 0 : cm.basis.threads;
    modal_info_.operations = cm.basis.operations;
    if (o.cutoff_hz > stepping.modal_cutoff_hz) {  // a shared basis: keep the modes below the cut-off
        const double w_cut = 2.0 * 3.14159265358979323846 * stepping.modal_cutoff_hz;
        Eigen::Index m = 0;
        while (m < cm.basis.omega_rad_s.size() && cm.basis.omega_rad_s[m] < w_cut) ++m;  // ascending
        fem::ModalBasis kept;
        kept.omega_rad_s = cm.basis.omega_rad_s.head(m);
        kept.phit = cm.basis.phit.topRows(m);
        kept.cutoff_hz = stepping.modal_cutoff_hz;
        kept.windows = cm.basis.windows;
        kept.operations = cm.basis.operations;
        kept.seconds = cm.basis.seconds;
        cm.basis = std::move(kept);  // the full basis freed here
        o.cutoff_hz = stepping.modal_cutoff_hz;
    }
    modal_info_.modes = cm.basis.count();
    modal_info_.highest_hz = cm.basis.highest_hz();
    modal_info_.cutoff_hz = o.cutoff_hz;
    modal_info_.seconds = cm.from_cache ? 0.0 : cm.basis.seconds;
    // The computation's CPU: all of obtaining the modes but the storing, which is small against it.
    modal_info_.compute_cpu_s = cm.from_cache ? 0.0 : modal_info_.obtain_cpu_s;
    modal_info_.from_cache = cm.from_cache;
    modal_info_.cache_path = cm.path;
    modal_info_.cache_rejected = cm.rejected;
    modal_info_.basis_bytes = static_cast<double>(cm.basis.bytes());
    const double cpu1 = cpu_now();
    const auto wall1 = wall_now();
    modal_ = std::make_unique<fem::ModalStepper>(model_, sys_, slack_, std::move(cm.basis), stepping.dt_s, d0, columns);
    modal_info_.setup_cpu_s = cpu_now() - cpu1;
    modal_info_.setup_wall_s = wall_since(wall1);
    n_ = sys_.n;
    mark_.assign(static_cast<std::size_t>(n_), -1);
    elong_.assign(slack_.size(), 0.0);
    for (std::size_t b = 0; b < slack_.size(); ++b) elong_[b] = modal_->elongation(b);
    state_.resize(n_);
    state_.d = d0;
    cur_ = state_;
}

// The trial at the watched and kept DOFs and the bars' elongations from the current coefficients;
// returns the largest change there (of d, and of the bars' elongations).
double CatenarySubsystem::refresh_modal() {
    using Profile = fem::ModalStepProfile;
    Profile& prof = modal_->profile();
    double change = 0.0;
    std::optional<Profile::Scope> timer;
    timer.emplace(prof, Profile::WatchedRows);
    for (int k : interest_) {
        double d, v;  // not a: read by no coupling; the catenary frames' steps take the full state
        modal_->trial_at(k, d, v);
        change = std::max(change, std::abs(d - cur_.d[k]));
        cur_.d[k] = d;
        cur_.v[k] = v;
    }
    timer.emplace(prof, Profile::SupportRows);
    for (int k : kept_)
        if (mark_[static_cast<std::size_t>(k)] != generation_) {
            const double d = modal_->displacement_at(k);
            change = std::max(change, std::abs(d - cur_.d[k]));
            cur_.d[k] = d;
        }
    timer.emplace(prof, Profile::DropperRows);
    for (std::size_t b = 0; b < slack_.size(); ++b) {
        const double e = modal_->elongation(b);
        change = std::max(change, std::abs(e - elong_[b]));
        elong_[b] = e;
    }
    return change;
}

}  // namespace railcosim::models
