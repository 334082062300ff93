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
                          const Eigen::VectorXd& f_extra, double tol_m, int max_iterations) {
    const SlackBars slack(model, sys);
    StaticResult r;
    Eigen::VectorXd base = sys.f_const + f_extra, rhs(sys.n);
    K.solve(base, r.d);
    for (r.iterations = 1; r.iterations <= max_iterations; ++r.iterations) {
        rhs = base;
        r.slack_bars = slack.add_compensation(r.d, rhs);
        if (r.slack_bars == 0) return r;
        Eigen::VectorXd next;
        K.solve(rhs, next);
        const double change = (next - r.d).lpNorm<Eigen::Infinity>();
        r.d = std::move(next);
        if (!r.d.allFinite()) throw NumericalError("static solution is not finite");
        if (change < tol_m) return r;
    }
    throw NumericalError(fmt::format("static slack iteration did not converge in {} iterations ({} slack bars)",
                                     max_iterations, r.slack_bars));
}

}  // namespace railcosim::fem
