// The flexible track as the time loop's FE subsystem (models/track_subsystem.hpp).
#include "models/track_subsystem.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <fmt/format.h>

#include "core/error.hpp"

namespace railcosim::models {

TrackSubsystem::TrackSubsystem(const TrackFeModel& model, std::function<std::string()> where)
    : model_(model), sys_(fem::assemble(model.fe)), where_(std::move(where)) {}

Eigen::VectorXd TrackSubsystem::static_displacement(const Eigen::VectorXd& f_extra) const {
    const fem::FactorisedSpd K(sys_.K);
    Eigen::VectorXd rhs = sys_.f_const;
    if (f_extra.size() > 0) {
        RAILCOSIM_CHECK(f_extra.size() == sys_.n, "static_displacement: load vector size");
        rhs += f_extra;
    }
    Eigen::VectorXd d(sys_.n);
    K.solve(rhs, d);
    return d;
}

// Each free DOF's arc position: the rail nodes' own; every other node the position of the
// first placed node it is joined to (beams and spring-dampers, breadth first from the rails:
// sleepers, ballast masses, sleeper beams). Nodes joined to none stay NaN (always active).
void TrackSubsystem::place_dofs() {
    const fem::FeModel& fe = model_.fe;
    const std::size_t nn = fe.nodes.size();
    std::vector<double> node_s(nn, std::numeric_limits<double>::quiet_NaN());
    std::vector<std::vector<int>> adj(nn);
    auto join = [&](int i, int j) {
        if (i < 0 || j < 0) return;
        adj[static_cast<std::size_t>(i)].push_back(j);
        adj[static_cast<std::size_t>(j)].push_back(i);
    };
    for (const fem::Beam& b : fe.beams) join(b.i, b.j);
    for (const fem::SpringDamper& sp : fe.springs) join(sp.i, sp.j);
    std::vector<int> queue;
    for (const RailMesh& r : model_.rails)
        for (std::size_t k = 0; k < r.nodes.size(); ++k) {
            node_s[static_cast<std::size_t>(r.nodes[k])] = r.s_m[k];
            queue.push_back(r.nodes[k]);
        }
    for (std::size_t q = 0; q < queue.size(); ++q)
        for (int j : adj[static_cast<std::size_t>(queue[q])])
            if (std::isnan(node_s[static_cast<std::size_t>(j)])) {
                node_s[static_cast<std::size_t>(j)] = node_s[static_cast<std::size_t>(queue[q])];
                queue.push_back(j);
            }
    dof_s_.assign(static_cast<std::size_t>(sys_.n), std::numeric_limits<double>::quiet_NaN());
    for (int a = 0; a < sys_.n; ++a) dof_s_[static_cast<std::size_t>(a)] = node_s[static_cast<std::size_t>(sys_.full_of[static_cast<std::size_t>(a)] / fem::kDofsPerNode)];
}

void TrackSubsystem::start(const Eigen::VectorXd& d0, const TrackStepping& stepping) {
    RAILCOSIM_CHECK(d0.size() == sys_.n, "TrackSubsystem::start: d0 size");
    RAILCOSIM_CHECK(stepping.dt_s > 0.0, "TrackSubsystem::start: time step");
    RAILCOSIM_CHECK(stepping.substeps >= 1 && (stepping.substeps == 1 || !stepping.hht),
                    "TrackSubsystem::start: substeps >= 1, trapezoidal rule with substeps");
    RAILCOSIM_CHECK(stepping.active_margin_m >= 0.0 && stepping.active_hysteresis_m >= 0.0 &&
                        (stepping.active_margin_m == 0.0 || !stepping.hht),
                    "TrackSubsystem::start: active section margins >= 0, trapezoidal rule with an active section");
    substeps_ = stepping.substeps;
    dt_ = stepping.dt_s;
    hht_ = stepping.hht;
    hht_alpha_ = stepping.hht_alpha;
    lazy_ = stepping.lazy_base && stepping.substeps == 1 && !stepping.hht;
    given_ = stepping.given_substep_loads && stepping.substeps > 1;
    margin_ = stepping.active_margin_m;
    hysteresis_ = stepping.active_hysteresis_m;
    influence_ = stepping.influence_iterations && lazy_;
    fused_ = stepping.fused_products;
    influence_capacity_ = std::max(stepping.influence_capacity, 1);
    if (influence_ && !no_bars_) {
        no_bars_ = std::make_unique<fem::SlackBars>(model_.fe, sys_);
        RAILCOSIM_CHECK(no_bars_->size() == 0, "TrackSubsystem: the track has no tension-only bars");
    }
    const int n = sys_.n;
    is_watched_.assign(static_cast<std::size_t>(n), 0);
    loaded_.reserve(64);
    solved_.reserve(64);
    watched_.reserve(64);
    watched_d_.reserve(64);
    f_.setZero(n);
    state_.resize(n);
    state_.d = d0;
    cur_ = state_;
    f_prev_.setZero(n);
    load_lo_ = stepping.active_from_m;
    load_hi_ = stepping.active_to_m;
    if (margin_ > 0.0 && dof_s_.empty()) place_dofs();
    build_section(load_lo_ - margin_, load_hi_ + margin_ + hysteresis_);
}

// The section [lo, hi] (the whole track when margin_ is 0, or when it covers every DOF): its DOFs,
// matrices and integrator, its state from state_. DOFs that leave the section are held with
// v = a = 0 (header).
void TrackSubsystem::build_section(double lo, double hi) {
    const int n = sys_.n;
    std::vector<int> act;
    act.reserve(static_cast<std::size_t>(n));
    for (int a = 0; a < n; ++a) {
        const double s = margin_ > 0.0 ? dof_s_[static_cast<std::size_t>(a)] : 0.0;
        if (margin_ == 0.0 || std::isnan(s) || (s >= lo && s <= hi)) act.push_back(a);
    }
    if (nm_) solves_done_ += nm_->solves();
    nm_.reset();
    const bool whole = static_cast<int>(act.size()) == n;
    if (!whole_ || !whole) {  // held DOFs: at rest where they are (those newly held included)
        std::vector<char> in(static_cast<std::size_t>(n), 0);
        for (int a : act) in[static_cast<std::size_t>(a)] = 1;
        for (int a = 0; a < n; ++a)
            if (!in[static_cast<std::size_t>(a)]) state_.v[a] = state_.a[a] = 0.0;
        cur_ = state_;
    }
    whole_ = whole;
    act_ = std::move(act);
    nw_ = static_cast<int>(act_.size());
    sec_lo_ = lo;
    sec_hi_ = hi;
    w_of_.assign(static_cast<std::size_t>(n), -1);
    for (int i = 0; i < nw_; ++i) w_of_[static_cast<std::size_t>(act_[static_cast<std::size_t>(i)])] = i;
    const fem::FeSystem* sys = &sys_;
    if (!whole_) {
        // The section's M, C, K (rows and columns of its DOFs) and its load: f_const minus the held
        // DOFs' coupling K_ao d_o (their v and a are zero).
        auto sub = std::make_unique<fem::FeSystem>();
        sub->n = nw_;
        auto extract = [&](const fem::SparseMatrix& A, fem::SparseMatrix& out) {
            std::vector<Eigen::Triplet<double>> t;
            t.reserve(static_cast<std::size_t>(A.nonZeros()));
            for (int c = 0; c < A.outerSize(); ++c) {
                const int wc = w_of_[static_cast<std::size_t>(c)];
                if (wc < 0) continue;
                for (fem::SparseMatrix::InnerIterator it(A, c); it; ++it) {
                    const int wr = w_of_[static_cast<std::size_t>(it.row())];
                    if (wr >= 0) t.emplace_back(wr, wc, it.value());
                }
            }
            out.resize(nw_, nw_);
            out.setFromTriplets(t.begin(), t.end());
            out.makeCompressed();
        };
        extract(sys_.M, sub->M);
        extract(sys_.C, sub->C);
        extract(sys_.K, sub->K);
        Eigen::VectorXd d_held = state_.d;
        for (int a : act_) d_held[a] = 0.0;
        const Eigen::VectorXd Kd = sys_.K * d_held;
        sub->f_const.resize(nw_);
        for (int i = 0; i < nw_; ++i) {
            const int a = act_[static_cast<std::size_t>(i)];
            sub->f_const[i] = sys_.f_const[a] - Kd[a];
        }
        sub_ = std::move(sub);
        sys = sub_.get();
    } else {
        sub_.reset();
    }
    // new, not make_unique: Newmark is not movable, and the conditional's prvalue is built in place.
    auto* newmark = new fem::Newmark(hht_ ? fem::Newmark::hht(*sys, dt_, hht_alpha_) : fem::Newmark(*sys, dt_));
    if (fused_) newmark->fuse_products();  // TrackStepping::fused_products (a no-op under HHT)
    nm_.reset(newmark);
    w_ = nm_->nonlinear_weight();
    ++sections_;
    if (influence_) {  // the columns are the section's (its factor): afresh
        if (cols_) cols_done_ += cols_->computed();
        cols_ = std::make_unique<InfluenceColumns>(*nm_, *no_bars_, nw_, influence_capacity_);
        a1_.setZero(nw_);
        f1w_.setZero(nw_);
        f1_loaded_.clear();
        dmark_.assign(static_cast<std::size_t>(nw_), -1);
        dlist_.clear();
        base_ = partial_ = false;
    }
    all_ = {0, nw_};
    a0_.setZero(nw_);
    z_.setZero(nw_);
    fw_.setZero(nw_);
    if (given_) {
        fsub_.assign(static_cast<std::size_t>(substeps_ - 1), Eigen::VectorXd::Zero(nw_));
        fsub_loaded_.assign(static_cast<std::size_t>(substeps_ - 1), {});
    }
    if (whole_) {
        ws_ = state_;
    } else {
        ws_.resize(nw_);
        ws_.t = state_.t;
        for (int i = 0; i < nw_; ++i) {
            const int a = act_[static_cast<std::size_t>(i)];
            ws_.d[i] = state_.d[a];
            ws_.v[i] = state_.v[a];
            ws_.a[i] = state_.a[a];
        }
    }
    wc_ = ws_;
}

void TrackSubsystem::scatter(const fem::FeState& w, fem::FeState& full) const {
    full.t = w.t;
    if (whole_) {
        full.d = w.d;
        full.v = w.v;
        full.a = w.a;
        return;
    }
    for (int i = 0; i < nw_; ++i) {
        const int a = act_[static_cast<std::size_t>(i)];
        full.d[a] = w.d[i];
        full.v[a] = w.v[i];
        full.a[a] = w.a[i];
    }
}

// Substeps under the held loads fw_ (zero off the loaded DOFs): each substep predicts from the
// last and solves with the same loads; wc_ ends at the exchange's end.
void TrackSubsystem::integrate_substeps() {
    wc_ = ws_;
    for (int j = 0; j < substeps_; ++j) {
        nm_->predict(wc_);
        if (loaded_.empty()) nm_->solve_base(wc_);
        else nm_->solve(fw_, wc_);
    }
    scatter(wc_, cur_);
}

void TrackSubsystem::begin_step(long step) {
    step_ = step;
    // Move the section when the last step's loads came within the margin of its ends.
    if (margin_ > 0.0 && !loaded_.empty() && (load_hi_ + margin_ > sec_hi_ || load_lo_ - margin_ < sec_lo_))
        build_section(load_lo_ - margin_, load_hi_ + margin_ + hysteresis_);
    for (int a : watched_) is_watched_[static_cast<std::size_t>(a)] = 0;
    watched_.clear();
    for (int a : loaded_) {
        f_[a] = 0.0;
        fw_[w_of_[static_cast<std::size_t>(a)]] = 0.0;
    }
    loaded_.clear();
    had_load_ = false;
    if (influence_) {
        for (int i : f1_loaded_) f1w_[i] = 0.0;
        f1_loaded_.clear();
        for (const auto& e : dlist_) dmark_[static_cast<std::size_t>(e.first)] = -1;
        dlist_.clear();
        base_ = partial_ = false;
    }
    if (given_) {  // the substeps are integrated by the first end_iteration, with the loads given
        for (std::size_t j = 0; j < fsub_.size(); ++j) {
            for (int i : fsub_loaded_[j]) fsub_[j][i] = 0.0;
            fsub_loaded_[j].clear();
        }
        pre_done_ = false;
        return;
    }
    if (substeps_ > 1) {
        integrate_substeps();  // the exchange without interface loads
        return;
    }
    if (nm_->needs_previous_nonlinear_force()) nm_->predict(ws_, &f_prev_);  // HHT (whole track): the last step's loads
    else nm_->predict(ws_);
    if (lazy_) return;     // the first end_iteration solves with its loads
    nm_->solve_base(wc_);  // the step without interface loads
    a0_ = wc_.a;
    scatter(wc_, cur_);
}

void TrackSubsystem::begin_iteration() {
    for (int a : loaded_) {
        f_[a] = 0.0;
        fw_[w_of_[static_cast<std::size_t>(a)]] = 0.0;
    }
    loaded_.clear();
}

void TrackSubsystem::watch(std::span<const int> dofs) {
    for (int a : dofs)
        if (a >= 0 && !is_watched_[static_cast<std::size_t>(a)]) {
            is_watched_[static_cast<std::size_t>(a)] = 1;
            watched_.push_back(a);
        }
}

int TrackSubsystem::section_dof(int dof) const {
    RAILCOSIM_CHECK(dof >= 0 && dof < sys_.n, "TrackSubsystem::add_load: not a free DOF");
    const int i = w_of_[static_cast<std::size_t>(dof)];
    if (i < 0)
        throw NumericalError(fmt::format("the track's active section ({:.2f} - {:.2f} m) does not hold a loaded DOF at s = {:.2f} m ({})",
                                         sec_lo_, sec_hi_, dof_s_.empty() ? 0.0 : dof_s_[static_cast<std::size_t>(dof)],
                                         where_ ? where_() : std::string("track")));
    return i;
}

void TrackSubsystem::add_substep_load(int substep, int dof, double value) {
    RAILCOSIM_CHECK(given_ && substep >= 0 && substep < substeps_ - 1, "TrackSubsystem::add_substep_load: no such substep");
    const int i = section_dof(dof);
    const auto j = static_cast<std::size_t>(substep);
    fsub_[j][i] += value;
    fsub_loaded_[j].push_back(i);
}

void TrackSubsystem::add_load(int dof, double value) {
    const int i = section_dof(dof);
    f_[dof] += value;
    fw_[i] += value;
    loaded_.push_back(dof);
}

double TrackSubsystem::end_iteration() {
    watched_d_.resize(watched_.size());
    for (std::size_t k = 0; k < watched_.size(); ++k) watched_d_[k] = cur_.d[watched_[k]];
    // The same loads as the trial was solved with (the usual last iteration of a step): nothing
    // changes, no solve. Compared exactly, entry by entry in the order they were added.
    bool same = had_load_ && loaded_.size() == solved_.size();
    for (std::size_t k = 0; same && k < loaded_.size(); ++k)
        same = loaded_[k] == solved_[k].first && f_[loaded_[k]] == solved_[k].second;
    if (same) {
        // cur_ is already the solution with these loads.
    } else if (given_) {
        if (!pre_done_) {  // the substeps before the last, once per exchange, under the given loads
            wc_ = ws_;
            for (std::size_t j = 0; j < fsub_.size(); ++j) {
                nm_->predict(wc_);
                if (fsub_loaded_[j].empty()) nm_->solve_base(wc_);
                else nm_->solve(fsub_[j], wc_);
            }
            nm_->predict(wc_);  // the last substep's predictor, kept for its iterations
            pre_done_ = true;
        }
        if (loaded_.empty()) nm_->solve_base(wc_);
        else nm_->solve(fw_, wc_);
        scatter(wc_, cur_);
        had_load_ = !loaded_.empty();
        solved_.clear();
        for (int a : loaded_) solved_.emplace_back(a, f_[a]);
    } else if (substeps_ > 1) {
        if (!loaded_.empty() || had_load_) integrate_substeps();
        had_load_ = !loaded_.empty();
        solved_.clear();
        for (int a : loaded_) solved_.emplace_back(a, f_[a]);
    } else if (lazy_ && influence_ && base_ && !loaded_.empty()) {
        influence_iteration();  // a1 + w Σ z_j (f − f1)_j at the watched DOFs, no solve
        had_load_ = true;
        solved_.clear();
        for (int a : loaded_) solved_.emplace_back(a, f_[a]);
    } else if (lazy_) {
        if (loaded_.empty()) nm_->solve_base(wc_);
        else nm_->solve(fw_, wc_);  // A a = r0 + w f
        scatter(wc_, cur_);
        partial_ = false;
        if (influence_) {  // the step's base for the iterations to come
            for (int i : f1_loaded_) f1w_[i] = 0.0;
            f1_loaded_.clear();
            base_ = !loaded_.empty();
            if (base_) {
                a1_ = wc_.a;
                for (int a : loaded_) {
                    const int i = w_of_[static_cast<std::size_t>(a)];
                    f1w_[i] = fw_[i];
                    f1_loaded_.push_back(i);
                }
            }
        }
        had_load_ = !loaded_.empty();
        solved_.clear();
        for (int a : loaded_) solved_.emplace_back(a, f_[a]);
    } else if (!loaded_.empty()) {
        nm_->apply_inverse(fw_, z_);  // A⁻¹ f_ext
        wc_.a = a0_ + w_ * z_;
        nm_->complete(std::span<const fem::IndexRange>(&all_, 1), wc_);
        scatter(wc_, cur_);
        had_load_ = true;
        solved_.clear();
        for (int a : loaded_) solved_.emplace_back(a, f_[a]);
    } else if (had_load_) {
        wc_.a = a0_;
        nm_->complete(std::span<const fem::IndexRange>(&all_, 1), wc_);
        scatter(wc_, cur_);
        had_load_ = false;
    }
    double change = 0.0;
    for (std::size_t k = 0; k < watched_.size(); ++k)
        change = std::max(change, std::abs(cur_.d[watched_[k]] - watched_d_[k]));
    return change;
}

// TrackStepping::influence_iterations: the trial of the loads fw_ from the step's base solve,
// a = a1 + w Σ_j z_j Δf_j with Δf = fw_ − f1w_ on the DOFs loaded in either, at the watched DOFs
// only (d, v there by Newmark's Eq. 11.7–11.8, as a solve gives them).
void TrackSubsystem::influence_iteration() {
    for (const auto& e : dlist_) dmark_[static_cast<std::size_t>(e.first)] = -1;
    dlist_.clear();
    auto add = [&](int i) {
        if (dmark_[static_cast<std::size_t>(i)] >= 0) return;
        dmark_[static_cast<std::size_t>(i)] = static_cast<int>(dlist_.size());
        dlist_.emplace_back(i, fw_[i] - f1w_[i]);
    };
    for (int a : loaded_) add(w_of_[static_cast<std::size_t>(a)]);
    for (int i : f1_loaded_) add(i);
    dslot_.resize(dlist_.size());
    for (std::size_t k = 0; k < dlist_.size(); ++k)
        dslot_[k] = dlist_[k].second != 0.0 ? cols_->slot(dlist_[k].first, step_) : -1;
    wsec_.clear();
    for (int a : watched_) {
        const int i = w_of_[static_cast<std::size_t>(a)];
        if (i >= 0) wsec_.push_back(i);  // a held DOF does not move
    }
    wa_.resize(wsec_.size());
    for (std::size_t m = 0; m < wsec_.size(); ++m) {
        const int i = wsec_[m];
        double acc = a1_[i];
        for (std::size_t k = 0; k < dlist_.size(); ++k)
            if (dslot_[k] >= 0) acc += cols_->column(dslot_[k])[i] * (w_ * dlist_[k].second);
        wa_[m] = acc;
    }
    nm_->update_at(wsec_, wa_, wc_);
    for (std::size_t m = 0; m < wsec_.size(); ++m) {
        const int i = wsec_[m];
        const int a = act_[static_cast<std::size_t>(i)];
        cur_.d[a] = wc_.d[i];
        cur_.v[a] = wc_.v[i];
        cur_.a[a] = wc_.a[i];
    }
    partial_ = true;
}

// The whole trial of the last influence iteration: a1 + w Σ z_j Δf_j over each column's ranges
// (the column is zero outside them), d and v from it, scattered.
void TrackSubsystem::complete_partial() {
    wc_.a = a1_;
    for (std::size_t k = 0; k < dlist_.size(); ++k) {
        if (dslot_[k] < 0) continue;
        const Eigen::VectorXd& z = cols_->column(dslot_[k]);
        const double c = w_ * dlist_[k].second;
        for (const InfluenceColumns::Range& r : cols_->ranges(dslot_[k]))
            wc_.a.segment(r.first, r.last - r.first) += c * z.segment(r.first, r.last - r.first);
    }
    nm_->complete(std::span<const fem::IndexRange>(&all_, 1), wc_);
    scatter(wc_, cur_);
    partial_ = false;
}

void TrackSubsystem::end_step(bool, sim::RunStatus& status) {
    if (partial_) complete_partial();
    cur_.t = wc_.t = nm_->next_time();
    if (nm_->needs_previous_nonlinear_force()) f_prev_ = f_;
    if (margin_ > 0.0 && !loaded_.empty()) {  // the loads' arc range, for the next section
        load_lo_ = std::numeric_limits<double>::infinity();
        load_hi_ = -load_lo_;
        for (int a : loaded_) {
            const double s = dof_s_[static_cast<std::size_t>(a)];
            if (std::isnan(s)) continue;
            load_lo_ = std::min(load_lo_, s);
            load_hi_ = std::max(load_hi_, s);
        }
    }
    long beyond = 0;
    for (Eigen::Index i = 0; i < wc_.d.size(); ++i) beyond += !(std::abs(wc_.d[i]) <= 1.0);
    if (beyond > 0)
        status.stop_reason = fmt::format(
            "the track state diverged at t = {:.4f} s ({}): displacements are not finite or exceed 1 m. "
            "Try a smaller time step, check the track data and the wheel loads",
            cur_.t, where_ ? where_() : std::string("track"));
}

void TrackSubsystem::commit() {
    std::swap(state_, cur_);
    std::swap(ws_, wc_);  // the held DOFs are the same in state_ and cur_ (build_section), never scattered
}

}  // namespace railcosim::models
