// Exact low-rank treatment of the nonlinear forces inside a Newmark step.
//
// The catenary is linear apart from forces that act through a handful of DOFs: the contact force
// (12 DOFs of the contact element, Eq. 7.10) and the slack compensation of droppers (Eq. 5.10,
// along each dropper's direction vector g). Within one step the acceleration is therefore
//     a = A⁻¹ (r0 + Σ_j b_j c_j) = a0 + Σ_j z_j c_j,     z_j = A⁻¹ b_j,
// where A is the factorised effective matrix, r0 the step's linear right-hand side, b_j either a
// unit DOF vector or a dropper vector g, and c_j the force coefficient. One solve gives a0; the
// columns z_j are computed once (one solve each) when first needed and cached; the iterations on
// the nonlinear forces then only update the DOFs those forces read, and the full state is
// assembled once at the end of the step. This is the same solution the thesis's iteration of
// full solves (§5.3) converges to, at the cost of about one solve per step.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "fem/nonlinear.hpp"
#include "fem/solver.hpp"

namespace railcosim::models {

class InfluenceColumns {
public:
    // Keys: a DOF index in [0, n), or n + k for tension-only bar k of `bars`.
    InfluenceColumns(fem::Newmark& nm, const fem::SlackBars& bars, int n, int capacity);
    // Slot of the column for `key`, computing it if needed. Slots used in `step` are never evicted.
    int slot(int key, long step);
    const Eigen::VectorXd& column(int slot) const { return cols_[static_cast<std::size_t>(slot)]; }
    long computed() const { return computed_; }

private:
    fem::Newmark& nm_;
    const fem::SlackBars& bars_;
    int n_;
    std::vector<Eigen::VectorXd> cols_;
    std::vector<int> key_of_slot_;
    std::vector<long> last_used_;
    std::vector<int> slot_of_key_;
    Eigen::VectorXd rhs_;
    long computed_ = 0;
};

}  // namespace railcosim::models
