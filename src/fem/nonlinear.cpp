#include "fem/nonlinear.hpp"

#include <fmt/format.h>

#include "core/error.hpp"

namespace railcosim::fem {

SlackBars::SlackBars(const FeModel& model, const FeSystem& sys) {
    for (std::size_t b = 0; b < model.bars.size(); ++b) {
        const Bar& bar = model.bars[b];
        if (!bar.tension_only) continue;
        Entry e;
        e.model_index = static_cast<int>(b);
        e.dofs = bar_free_dofs(sys, bar);
        e.g = bar_direction_vector(model.nodes[static_cast<std::size_t>(bar.i)].p0_W,
                                   model.nodes[static_cast<std::size_t>(bar.j)].p0_W);
        e.k = bar.k_axial_N_per_m;
        e.n0 = bar.tension_N;
        e.ratio = bar.compression_stiffness_ratio;
        bars_.push_back(e);
    }
}

double SlackBars::linear_force(const Entry& e, const Eigen::VectorXd& d) const {
    double elongation = 0.0;
    for (int k = 0; k < 6; ++k) {
        const int a = e.dofs[static_cast<std::size_t>(k)];
        if (a >= 0) elongation += e.g[k] * d[a];
    }
    return e.n0 + e.k * elongation;
}

double SlackBars::force(std::size_t k, const Eigen::VectorXd& d) const {
    const double n = linear_force(bars_[k], d);
    return n >= 0.0 ? n : bars_[k].ratio * n;
}

double SlackBars::compensation(std::size_t k, const Eigen::VectorXd& d) const {
    const double n = linear_force(bars_[k], d);
    return n < 0.0 ? (1.0 - bars_[k].ratio) * n : 0.0;  // Eq. 5.10: cancels the compressive part carried by K
}

int SlackBars::add_compensation(const Eigen::VectorXd& d, Eigen::VectorXd& f) const {
    int slack = 0;
    for (std::size_t b = 0; b < bars_.size(); ++b) {
        const Entry& e = bars_[b];
        const double comp = compensation(b, d);
        if (comp == 0.0) continue;
        ++slack;
        for (int k = 0; k < 6; ++k) {
            const int a = e.dofs[static_cast<std::size_t>(k)];
            if (a >= 0) f[a] += e.g[k] * comp;
        }
    }
    return slack;
}

StaticResult solve_static(const FeModel& model, const FeSystem& sys, const FactorisedSpd& K,
                          const Eigen::VectorXd& f_extra, int max_iterations) {
    // Active-set iteration on the slack bars, each pass solved exactly: with the slack set S fixed,
    //   d = d_base + Σ_s z_s c_s,  z_s = K⁻¹ g_s,  c_s = (1 − r_s)(N0_s + k_s g_s·d)   (Eq. 14.8)
    // is linear in c, (I − diag((1−r)k) G) c = (1−r)(N0 + k g·d_base) with G_st = g_s·z_t.
    // Repeating the plain fixed point instead converges like (k_bar / (k_bar + k_support))^n,
    // far too slowly for stiff droppers on soft supports.
    const SlackBars bars(model, sys);
    StaticResult r;
    Eigen::VectorXd d_base;
    K.solve(sys.f_const + f_extra, d_base);
    r.d = d_base;
    std::vector<std::size_t> slack_set;
    std::vector<Eigen::VectorXd> z;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(sys.n);
    auto dot_g = [&](std::size_t b, const Eigen::VectorXd& x) {
        double s = 0.0;
        for (int k = 0; k < 6; ++k) {
            const int a = bars.dofs(b)[static_cast<std::size_t>(k)];
            if (a >= 0) s += bars.direction(b)[k] * x[a];
        }
        return s;
    };
    for (r.iterations = 1; r.iterations <= max_iterations; ++r.iterations) {
        std::vector<std::size_t> now;
        for (std::size_t b = 0; b < bars.size(); ++b)
            if (bars.compensation(b, r.d) != 0.0) now.push_back(b);
        r.slack_bars = static_cast<int>(now.size());
        if (now == slack_set) return r;
        slack_set = now;
        z.resize(slack_set.size());
        for (std::size_t i = 0; i < slack_set.size(); ++i) {
            rhs.setZero();
            for (int k = 0; k < 6; ++k) {
                const int a = bars.dofs(slack_set[i])[static_cast<std::size_t>(k)];
                if (a >= 0) rhs[a] += bars.direction(slack_set[i])[k];
            }
            K.solve(rhs, z[i]);
        }
        const auto m = static_cast<Eigen::Index>(slack_set.size());
        Eigen::MatrixXd A = Eigen::MatrixXd::Identity(m, m);
        Eigen::VectorXd b(m);
        for (Eigen::Index i = 0; i < m; ++i) {
            const std::size_t bi = slack_set[static_cast<std::size_t>(i)];
            const double scale = (1.0 - bars.ratio(bi)) * bars.stiffness(bi);
            b[i] = (1.0 - bars.ratio(bi)) * bars.pre_stress(bi) + scale * dot_g(bi, d_base);
            for (Eigen::Index j = 0; j < m; ++j) A(i, j) -= scale * dot_g(bi, z[static_cast<std::size_t>(j)]);
        }
        const Eigen::VectorXd c = A.partialPivLu().solve(b);
        r.d = d_base;
        for (Eigen::Index i = 0; i < m; ++i) r.d += c[i] * z[static_cast<std::size_t>(i)];
        if (!r.d.allFinite()) throw NumericalError("static solution is not finite");
    }
    throw NumericalError(fmt::format("static slack iteration did not settle on a set of slack bars in {} passes "
                                     "({} slack bars)", max_iterations, r.slack_bars));
}

}  // namespace railcosim::fem
