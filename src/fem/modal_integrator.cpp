#include "fem/modal_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <fmt/format.h>

#include "core/error.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace railcosim::fem {
namespace {

// The step's row products (docs/modal-solver.md, "Performance", 2026-12-25): Σ a_i x_i with four
// independent accumulators of two doubles (Eigen's dot keeps two, and the add latency, not the
// loads, bounded it), summed in a fixed order: the same bits on every run. Measured on the
// step's 143 rows × 4609 modes: 168–177 µs per step against 225–243 µs for Eigen's products.
// (Single-precision rows with these sums in double: 155 µs, but 2–6e-4 N on the contact force of
// the nearly-all-modes tests, beyond their guards, and n·m floats more at the set-up: not kept.)
double dot4(const double* a, const double* x, int m) {
    int i = 0;
    double s = 0.0;
#if defined(__SSE2__)
    __m128d s0 = _mm_setzero_pd(), s1 = s0, s2 = s0, s3 = s0;
    for (; i + 8 <= m; i += 8) {
        s0 = _mm_add_pd(s0, _mm_mul_pd(_mm_loadu_pd(a + i), _mm_loadu_pd(x + i)));
        s1 = _mm_add_pd(s1, _mm_mul_pd(_mm_loadu_pd(a + i + 2), _mm_loadu_pd(x + i + 2)));
        s2 = _mm_add_pd(s2, _mm_mul_pd(_mm_loadu_pd(a + i + 4), _mm_loadu_pd(x + i + 4)));
        s3 = _mm_add_pd(s3, _mm_mul_pd(_mm_loadu_pd(a + i + 6), _mm_loadu_pd(x + i + 6)));
    }
    double r[2];
    _mm_storeu_pd(r, _mm_add_pd(_mm_add_pd(s0, s1), _mm_add_pd(s2, s3)));
    s = r[0] + r[1];
#endif
    for (; i < m; ++i) s += a[i] * x[i];
    return s;
}

// The two sums of one row with the columns of x (m × 2, column-major: d and v): one load of the
// row feeds both (two accumulators each; the order of the former three-column sum, so the same bits).
Eigen::Vector2d dot2(const double* a, const double* x, int m) {
    const double *x0 = x, *x1 = x + m;
    int i = 0;
    Eigen::Vector2d out = Eigen::Vector2d::Zero();
#if defined(__SSE2__)
    __m128d d0 = _mm_setzero_pd(), d1 = d0, v0 = d0, v1 = d0;
    for (; i + 4 <= m; i += 4) {
        const __m128d lo = _mm_loadu_pd(a + i), hi = _mm_loadu_pd(a + i + 2);
        d0 = _mm_add_pd(d0, _mm_mul_pd(lo, _mm_loadu_pd(x0 + i)));
        d1 = _mm_add_pd(d1, _mm_mul_pd(hi, _mm_loadu_pd(x0 + i + 2)));
        v0 = _mm_add_pd(v0, _mm_mul_pd(lo, _mm_loadu_pd(x1 + i)));
        v1 = _mm_add_pd(v1, _mm_mul_pd(hi, _mm_loadu_pd(x1 + i + 2)));
    }
    double r[2];
    _mm_storeu_pd(r, _mm_add_pd(d0, d1));
    out[0] = r[0] + r[1];
    _mm_storeu_pd(r, _mm_add_pd(v0, v1));
    out[1] = r[0] + r[1];
#endif
    for (; i < m; ++i) {
        out[0] += a[i] * x0[i];
        out[1] += a[i] * x1[i];
    }
    return out;
}

}  // namespace

double ModalStepProfile::now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string ModalStepProfile::table(int modes) const {
    static const char* const names[Count] = {
        "predictor and base [d, v, a] (O(m))", "dampers' terms and Woodbury (O(m r))", "watched rows (contact window)",
        "support rows (uplift, d only)", "dropper rows (G q and column sums)", "slack solve", "new load columns",
        "Newmark update (O(m))", "recording", "whole step"};
    const double per = steps > 0 ? 1e6 / static_cast<double>(steps) : 0.0;
    std::string out = fmt::format("modal step profile: {} steps, {} modes, thread CPU µs per step\n", steps, modes);
    double items = 0.0;
    for (int i = 0; i < Step; ++i) items += seconds[i];
    for (int i = 0; i <= Step; ++i)
        out += fmt::format("  {:<40} {:9.1f} µs  {:5.1f} %\n", names[i], seconds[i] * per,
                           seconds[Step] > 0.0 ? 100.0 * seconds[i] / seconds[Step] : 0.0);
    out += fmt::format("  {:<40} {:9.1f} µs  {:5.1f} %\n", "rest (contact, pantograph, loop)", (seconds[Step] - items) * per,
                       seconds[Step] > 0.0 ? 100.0 * (seconds[Step] - items) / seconds[Step] : 0.0);
    return out;
}

// The set-up: everything of size n is done here, once (docs/modal-solver.md, "cost").
ModalStepper::ModalStepper(const FeModel& model, const FeSystem& sys, const SlackBars& bars, ModalBasis basis,
                           double dt, const Eigen::VectorXd& d0, int column_capacity)
    : sys_(sys), bars_(bars), n_(sys.n), m_(basis.count()), dt_(dt), capacity_(std::max(8, column_capacity)) {
    RAILCOSIM_CHECK(dt > 0.0, "time step must be positive");
    RAILCOSIM_CHECK(basis.phit.cols() == n_, "modal basis: its size does not match the model");
    if (const char* e = std::getenv("RAILCOSIM_MODAL_PROFILE"); e && *e == '1') profile_.on = true;
    // Φᵀ is taken over, not copied (the basis is n·m doubles): everything below reads it.
    phit_ = std::move(basis.phit);
    omega2_ = basis.omega_rad_s.array().square();
    // C = C_R + C_S: C_S assembled from the same model with no Rayleigh damping (same DOFs).
    FeModel dampers_only = model;
    for (Rayleigh& r : dampers_only.damping_groups) r = Rayleigh{};
    const SparseMatrix C_S = assemble(dampers_only).C;
    SparseMatrix C_R = sys.C - C_S;
    C_R.prune(0.0);  // none at all without Rayleigh damping (EN 50318): then c_i = 0 without n·m work
    c_modal_.setZero(m_);
    if (C_R.nonZeros() > 0) {
        // c_i = φᵢᵀ C_R φᵢ, 64 modes at a time (a block of Φ of n × 64, not all of Φ).
        for (int i0 = 0; i0 < m_; i0 += 64) {
            const int cnt = std::min(64, m_ - i0);
            const Eigen::MatrixXd block = phit_.middleRows(i0, cnt).transpose();
            const Eigen::MatrixXd cblock = C_R * block;
            for (int i = 0; i < cnt; ++i) c_modal_[i0 + i] = block.col(i).dot(cblock.col(i));
        }
    }
    std::vector<bool> is_damper(static_cast<std::size_t>(n_), false);
    for (int j = 0; j < C_S.outerSize(); ++j)
        for (SparseMatrix::InnerIterator it(C_S, j); it; ++it)
            if (it.value() != 0.0) is_damper[static_cast<std::size_t>(it.row())] = true;
    for (int k = 0; k < n_; ++k)
        if (is_damper[static_cast<std::size_t>(k)]) damper_dofs_.push_back(k);
    const int r = static_cast<int>(damper_dofs_.size());
    psi_.resize(m_, r);
    c_ss_.resize(r, r);
    for (int a = 0; a < r; ++a) {
        psi_.col(a) = phit_.col(damper_dofs_[static_cast<std::size_t>(a)]);
        for (int b = 0; b < r; ++b) c_ss_(a, b) = C_S.coeff(damper_dofs_[static_cast<std::size_t>(a)], damper_dofs_[static_cast<std::size_t>(b)]);
    }
    // A_q = D + Ψ G Ψᵀ, D = I + γΔt C_q,R + βΔt² Ω², G = γΔt C_SS; Woodbury:
    // A_q⁻¹ = D⁻¹ − Y G (I + Ψᵀ Y G)⁻¹ Yᵀ with Y = D⁻¹ Ψ (G may be singular: a damper between two nodes).
    diag_ = 1.0 + gamma_ * dt_ * c_modal_.array() + beta_ * dt_ * dt_ * omega2_.array();
    y_ = diag_.cwiseInverse().asDiagonal() * psi_;
    const Eigen::MatrixXd G = gamma_ * dt_ * c_ss_;
    if (r > 0) w_ = G * (Eigen::MatrixXd::Identity(r, r) + psi_.transpose() * y_ * G).fullPivLu().inverse();
    // Bars: their elongation gᵀ u per mode (Gᵀ, m × bars: one bar's m values contiguous).
    gt_.setZero(m_, static_cast<Eigen::Index>(bars.size()));
    for (std::size_t b = 0; b < bars.size(); ++b)
        for (int k = 0; k < 6; ++k) {
            const int a = bars.dofs(b)[static_cast<std::size_t>(k)];
            if (a >= 0) gt_.col(static_cast<Eigen::Index>(b)) += bars.direction(b)[k] * phit_.col(a);
        }
    // The start: f_s = K d0 − f_const, and base = d0 − R f_s = K⁻¹ f_const + Φ Ω⁻² Φᵀ f_s.
    K_ = std::make_unique<FactorisedSpd>(sys.K);
    const Eigen::VectorXd f_s = sys.K * d0 - sys.f_const;
    p_s_.noalias() = phit_ * f_s;
    K_->solve(sys.f_const, base_);
    base_.noalias() += phit_.transpose() * (p_s_.array() / omega2_.array()).matrix();
    bar_base_.resize(static_cast<Eigen::Index>(bars.size()));
    for (std::size_t b = 0; b < bars.size(); ++b) {
        double e = 0.0;
        for (int k = 0; k < 6; ++k) {
            const int a = bars.dofs(b)[static_cast<std::size_t>(k)];
            if (a >= 0) e += bars.direction(b)[k] * base_[a];
        }
        bar_base_[static_cast<Eigen::Index>(b)] = e;
    }
    q_.setZero(m_); qd_.setZero(m_); qdd_.setZero(m_);
    q1_ = q_; qd1_ = qd_; qdd1_ = qdd_;
    dp_.setZero(m_); vp_.setZero(m_); rhs_.setZero(m_); a0_.setZero(m_); tmp_.setZero(m_); tmp_r_.setZero(r);
    end0_.setZero(m_, 3);
    bar0_.setZero(static_cast<Eigen::Index>(bars.size()));
    dof0_.assign(static_cast<std::size_t>(n_), Eigen::Vector2d::Zero());
    dof_step_.assign(static_cast<std::size_t>(n_), -1);
    dofd0_.assign(static_cast<std::size_t>(n_), 0.0);
    dofd_step_.assign(static_cast<std::size_t>(n_), -1);
    slot_of_key_.assign(static_cast<std::size_t>(n_) + bars.size(), -1);
}

void ModalStepper::solve_modal(const Eigen::VectorXd& rhs, Eigen::VectorXd& x) const {
    x = rhs.cwiseQuotient(diag_);
    if (w_.size() > 0) x.noalias() -= y_ * (w_ * (y_.transpose() * rhs));
}

void ModalStepper::predict(double t) {
    const double dt = dt_;
    if (profile_.on) ++profile_.steps;
    // The predictor's time without the dampers' terms inside it (timed apart, as Dampers).
    struct PredictorTimer {
        ModalStepProfile& p;
        double t0, dampers0;
        ~PredictorTimer() {
            if (p.on)
                p.seconds[ModalStepProfile::Predictor] +=
                    ModalStepProfile::now() - t0 - (p.seconds[ModalStepProfile::Dampers] - dampers0);
        }
    } timer{profile_, profile_.on ? ModalStepProfile::now() : 0.0, profile_.seconds[ModalStepProfile::Dampers]};
    dp_ = q_ + dt * qd_ + (0.5 * dt * dt * (1.0 - 2.0 * beta_)) * qdd_;   // Eq. 11.5, per mode
    vp_ = qd_ + (dt * (1.0 - gamma_)) * qdd_;                             // Eq. 11.6
    // rhs = −Φᵀ f_s − C_q ṽ − Ω² d̃ (the loads Φᵀ f enter through the columns)
    rhs_ = -p_s_ - c_modal_.cwiseProduct(vp_) - omega2_.cwiseProduct(dp_);
    {
        ModalStepProfile::Scope dampers(profile_, ModalStepProfile::Dampers);
        if (psi_.cols() > 0) rhs_.noalias() -= psi_ * (c_ss_ * (psi_.transpose() * vp_));
        solve_modal(rhs_, a0_);
    }
    end0_.col(0) = dp_ + (beta_ * dt * dt) * a0_;
    end0_.col(1) = vp_ + (gamma_ * dt) * a0_;
    end0_.col(2) = a0_;
    ++step_id_;
    bars0_valid_ = false;
    for (const Active& c : active_) cols_[static_cast<std::size_t>(c.slot)].last_used = step_id_;  // kept as the first guess
    t_next_ = t + dt;
}

int ModalStepper::column(int key, long) {
    int s = slot_of_key_[static_cast<std::size_t>(key)];
    if (s >= 0) {
        cols_[static_cast<std::size_t>(s)].last_used = step_id_;
        return s;
    }
    if (static_cast<int>(cols_.size()) < capacity_) {
        s = static_cast<int>(cols_.size());
        cols_.emplace_back();
    } else {
        // Least recently used (lowest index on ties: deterministic); grow if all are in use this step.
        s = 0;
        for (std::size_t k = 1; k < cols_.size(); ++k)
            if (cols_[k].last_used < cols_[static_cast<std::size_t>(s)].last_used) s = static_cast<int>(k);
        if (cols_[static_cast<std::size_t>(s)].last_used == step_id_) {
            s = static_cast<int>(cols_.size());
            cols_.emplace_back();
        }
    }
    ModalStepProfile::Scope timer(profile_, ModalStepProfile::Columns);
    Column& c = cols_[static_cast<std::size_t>(s)];
    if (c.key >= 0) slot_of_key_[static_cast<std::size_t>(c.key)] = -1;
    c.key = key;
    c.last_used = step_id_;
    c.load.clear();
    c.at.clear();
    if (key < n_) {
        c.load.emplace_back(key, 1.0);
    } else {
        const auto b = static_cast<std::size_t>(key - n_);
        for (int k = 0; k < 6; ++k) {
            const int a = bars_.dofs(b)[static_cast<std::size_t>(k)];
            if (a >= 0) c.load.emplace_back(a, bars_.direction(b)[k]);
        }
    }
    // K⁻¹ b (one solve, of size n: the residual flexibility's static part), Φᵀ b, A_q⁻¹ Φᵀ b.
    Eigen::VectorXd b = Eigen::VectorXd::Zero(n_);
    tmp_.setZero();
    for (const auto& [a, v] : c.load) {
        b[a] += v;
        tmp_ += v * phit_.col(a);
    }
    K_->solve(b, c.kinv);
    ++solves_;
    solve_modal(tmp_, c.z);
    c.w = (beta_ * dt_ * dt_) * c.z - tmp_.cwiseQuotient(omega2_);
    c.bar.resize(static_cast<Eigen::Index>(bars_.size()));
    for (Eigen::Index bb = 0; bb < c.bar.size(); ++bb) c.bar[bb] = dot4(gt_.col(bb).data(), c.w.data(), m_);
    for (std::size_t bb = 0; bb < bars_.size(); ++bb)
        for (int k = 0; k < 6; ++k) {
            const int a = bars_.dofs(bb)[static_cast<std::size_t>(k)];
            if (a >= 0) c.bar[static_cast<Eigen::Index>(bb)] += bars_.direction(bb)[k] * c.kinv[a];
        }
    ++columns_;
    slot_of_key_[static_cast<std::size_t>(key)] = s;
    return s;
}

// Per unit coefficient of column c at DOF k: d = K⁻¹b[k] + Φ_k·w, v = γΔt Φ_k·z, a = Φ_k·z.
const Eigen::Vector3d& ModalStepper::column_at(Column& c, int k) {
    auto it = c.at.find(k);
    if (it != c.at.end()) return it->second;
    const double* phi = phit_.col(k).data();
    const double pz = dot4(phi, c.z.data(), m_);
    return c.at.emplace(k, Eigen::Vector3d(c.kinv[k] + dot4(phi, c.w.data(), m_), gamma_ * dt_ * pz, pz)).first->second;
}

void ModalStepper::trial_at(int k, double& d, double& v) {
    const auto uk = static_cast<std::size_t>(k);
    if (dof_step_[uk] != step_id_) {
        dof0_[uk] = dot2(phit_.col(k).data(), end0_.data(), m_);
        dof0_[uk][0] += base_[k];
        dof_step_[uk] = step_id_;
    }
    Eigen::Vector2d x = dof0_[uk];
    for (const Active& ac : active_)
        if (ac.coef != 0.0) x += ac.coef * column_at(cols_[static_cast<std::size_t>(ac.slot)], k).head<2>();
    d = x[0];
    v = x[1];
}

double ModalStepper::displacement_at(int k) {
    const auto uk = static_cast<std::size_t>(k);
    double d;
    if (dof_step_[uk] == step_id_) {
        d = dof0_[uk][0];
    } else {
        if (dofd_step_[uk] != step_id_) {
            dofd0_[uk] = dot4(phit_.col(k).data(), end0_.data(), m_) + base_[k];
            dofd_step_[uk] = step_id_;
        }
        d = dofd0_[uk];
    }
    for (const Active& ac : active_)
        if (ac.coef != 0.0) d += ac.coef * column_at(cols_[static_cast<std::size_t>(ac.slot)], k)[0];
    return d;
}

double ModalStepper::elongation(std::size_t bar) {
    if (!bars0_valid_) {
        bar0_ = bar_base_;
        for (Eigen::Index b = 0; b < bar0_.size(); ++b) bar0_[b] += dot4(gt_.col(b).data(), end0_.data(), m_);  // G q
        bars0_valid_ = true;
    }
    double e = bar0_[static_cast<Eigen::Index>(bar)];
    for (const Active& ac : active_)
        if (ac.coef != 0.0) e += ac.coef * cols_[static_cast<std::size_t>(ac.slot)].bar[static_cast<Eigen::Index>(bar)];
    return e;
}

void ModalStepper::set_loads(std::span<const std::pair<int, double>> loads, long step) {
    active_.clear();
    for (const auto& [key, value] : loads) active_.push_back({column(key, step), value});
}

int ModalStepper::set_loads_with_slack(std::span<const std::pair<int, double>> interface, long step, int max_passes) {
    const int n = n_;
    // The slack solve's time without the new columns it asks for (timed apart, as Columns).
    const double t0 = profile_.on ? ModalStepProfile::now() : 0.0, cols0 = profile_.seconds[ModalStepProfile::Columns];
    struct SlackTimer {
        ModalStepProfile& p;
        double t0, cols0;
        ~SlackTimer() {
            if (p.on) p.seconds[ModalStepProfile::Slack] += ModalStepProfile::now() - t0 - (p.seconds[ModalStepProfile::Columns] - cols0);
        }
    } slack_timer{profile_, t0, cols0};
    // The interface loads alone: the bars' elongations under them.
    set_loads(interface, step);
    const Eigen::Index nb = static_cast<Eigen::Index>(bars_.size());
    Eigen::VectorXd e_c(nb);
    for (Eigen::Index b = 0; b < nb; ++b) e_c[b] = elongation(static_cast<std::size_t>(b));
    std::vector<int> slack, next;
    for (Eigen::Index b = 0; b < nb; ++b)
        if (bars_.pre_stress(static_cast<std::size_t>(b)) + bars_.stiffness(static_cast<std::size_t>(b)) * e_c[b] < 0.0)
            slack.push_back(static_cast<int>(b));
    Eigen::VectorXd c;
    std::vector<int> slots;
    for (int pass = 0; pass < max_passes; ++pass) {
        const auto ns = static_cast<Eigen::Index>(slack.size());
        slots.clear();
        for (int b : slack) slots.push_back(column(n + b, step));
        Eigen::MatrixXd A = Eigen::MatrixXd::Identity(ns, ns);
        Eigen::VectorXd rhs(ns);
        for (Eigen::Index i = 0; i < ns; ++i) {
            const auto b = static_cast<std::size_t>(slack[static_cast<std::size_t>(i)]);
            const double w = (1.0 - bars_.ratio(b)) * bars_.stiffness(b);
            rhs[i] = (1.0 - bars_.ratio(b)) * (bars_.pre_stress(b) + bars_.stiffness(b) * e_c[static_cast<Eigen::Index>(b)]);
            for (Eigen::Index j = 0; j < ns; ++j)
                A(i, j) -= w * cols_[static_cast<std::size_t>(slots[static_cast<std::size_t>(j)])].bar[static_cast<Eigen::Index>(b)];
        }
        c = ns > 0 ? Eigen::VectorXd(A.partialPivLu().solve(rhs)) : Eigen::VectorXd();
        // The linear force of every bar with these compensations: the new slack set.
        next.clear();
        for (Eigen::Index b = 0; b < nb; ++b) {
            double e = e_c[b];
            for (Eigen::Index j = 0; j < ns; ++j) e += c[j] * cols_[static_cast<std::size_t>(slots[static_cast<std::size_t>(j)])].bar[b];
            if (bars_.pre_stress(static_cast<std::size_t>(b)) + bars_.stiffness(static_cast<std::size_t>(b)) * e < 0.0)
                next.push_back(static_cast<int>(b));
        }
        if (next == slack) break;
        slack.swap(next);
    }
    const auto ns = static_cast<Eigen::Index>(slack.size());
    for (Eigen::Index j = 0; j < ns && j < c.size(); ++j) active_.push_back({slots[static_cast<std::size_t>(j)], c[j]});
    return static_cast<int>(ns);
}

bool ModalStepper::complete() {
    ModalStepProfile::Scope timer(profile_, ModalStepProfile::Update);
    qdd1_ = a0_;
    for (const Active& ac : active_)
        if (ac.coef != 0.0) qdd1_.noalias() += ac.coef * cols_[static_cast<std::size_t>(ac.slot)].z;
    q1_ = dp_ + (beta_ * dt_ * dt_) * qdd1_;   // Eq. 11.7
    qd1_ = vp_ + (gamma_ * dt_) * qdd1_;       // Eq. 11.8
    return q1_.allFinite() && qd1_.allFinite();
}

void ModalStepper::full_state(FeState& s) const {
    // d = base + Φ (q − Σ c_j Ω⁻² Φᵀ b_j) + Σ c_j K⁻¹ b_j, with Ω⁻² Φᵀ b_j = βΔt² z_j − w_j.
    Eigen::VectorXd x = q1_;
    for (const Active& ac : active_) {
        const Column& c = cols_[static_cast<std::size_t>(ac.slot)];
        x -= ac.coef * ((beta_ * dt_ * dt_) * c.z - c.w);
    }
    s.d = base_;
    s.d.noalias() += phit_.transpose() * x;
    for (const Active& ac : active_) s.d += ac.coef * cols_[static_cast<std::size_t>(ac.slot)].kinv;
    s.v.noalias() = phit_.transpose() * qd1_;
    s.a.noalias() = phit_.transpose() * qdd1_;
    s.t = t_next_;
}

}  // namespace railcosim::fem
