// Nonlinear forces of the FE structure that keep the matrices constant: slack compensation of
// tension-only bars (droppers, thesis Eq. 5.10 / 14.8), and the static solver that iterates on it.
//
// A tension-only bar carries N = N0 + k·(g·u) (pre-stress plus elastic part). Its full stiffness
// stays in K; when N < 0 the compensating force f^d = g·(1 − r)·N is added to the right-hand side,
// so the bar's net force becomes r·N (r: residual compression stiffness ratio; 0 = fully slack).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <vector>

#include "fem/model.hpp"
#include "fem/solver.hpp"

namespace railcosim::fem {

class SlackBars {
public:
    SlackBars(const FeModel& model, const FeSystem& sys);
    // Adds the compensating forces for displacement d to f (free DOFs); returns how many bars are slack.
    int add_compensation(const Eigen::VectorXd& d, Eigen::VectorXd& f) const;
    // Axial force of tension-only bar k (index into the list of tension-only bars) at displacement d,
    // with the slack law applied (r·N when compressed).
    double force(std::size_t k, const Eigen::VectorXd& d) const;
    // Compensating force coefficient of bar k: f^d = g·c with c = (1 − r)·N when N < 0, else 0.
    double compensation(std::size_t k, const Eigen::VectorXd& d) const;
    std::size_t size() const { return bars_.size(); }
    int model_index(std::size_t k) const { return bars_[k].model_index; }
    const std::array<int, 6>& dofs(std::size_t k) const { return bars_[k].dofs; }
    const Eigen::Matrix<double, 6, 1>& direction(std::size_t k) const { return bars_[k].g; }
    double stiffness(std::size_t k) const { return bars_[k].k; }
    double pre_stress(std::size_t k) const { return bars_[k].n0; }
    double ratio(std::size_t k) const { return bars_[k].ratio; }

private:
    struct Entry {
        int model_index;
        std::array<int, 6> dofs;
        Eigen::Matrix<double, 6, 1> g;
        double k, n0, ratio;
    };
    double linear_force(const Entry& e, const Eigen::VectorXd& d) const;
    std::vector<Entry> bars_;
};

struct StaticResult {
    Eigen::VectorXd d;
    int iterations = 0;
    int slack_bars = 0;
};

// K d = f_const + f_extra + f^d(d): active-set iteration on the slack bars, each pass solved
// exactly (low-rank correction); stops when the slack set no longer changes. Throws NumericalError if the set does not settle in max_iterations.
StaticResult solve_static(const FeModel& model, const FeSystem& sys, const FactorisedSpd& K,
                          const Eigen::VectorXd& f_extra, int max_iterations = 50);

}  // namespace railcosim::fem
