// Component-mode synthesis of a linear structure: the Craig–Bampton reduction (issue 19; Craig &
// Bampton, "Coupling of substructures for dynamic analyses", AIAA J. 6(7), 1968; Craig & Kurdila,
// Fundamentals of Structural Dynamics, 2nd ed., ch. 19 "Component-mode synthesis", §19.3).
//
// The free DOFs split into boundary DOFs B (kept as physical coordinates) and interior DOFs I. The
// interior splits into components: the connected sets of K_II ∪ M_II ∪ C_II (on a catenary, one
// wire segment between two clamps). Per component s, with its bounding boundary DOFs B_s:
//     fixed-interface modes   K_II^s φ = ω² M_II^s φ,  φᵀ M_II^s φ = 1, kept for ω < 2π f_cut (Φ_s)
//     constraint modes        Ψ_s = −(K_II^s)⁻¹ K_IB^s
// and the interior displacement is d_I = Ψ_s d_Bs + Φ_s q_s. With x = [d_B; q] and d = T x:
//     K_r = Tᵀ K T:  K_BB − Σ K_BI^s (K_II^s)⁻¹ K_IB^s (the statically condensed, exact, stiffness),
//                    K_qB = 0, K_qq = Ω² (exactly, not by a product)
//     M_r = Tᵀ M T,  M_qq = I,  M_qB = Φᵀ (M_IB + M_II Ψ)
//     C_r = Tᵀ C T,  f_r = Tᵀ f
// Every block couples a component's modes only to its own B_s, so the reduced matrices are sparse
// and their size grows with the number of components, not with the elements inside them.
//
// Statics: a load on boundary DOFs is carried exactly (the constraint modes span the static
// response). A load inside a component is exact on the boundary (its condensed load Ψᵀ f_I is);
// inside, the truncated modes' static part is the residual flexibility
//     R_s = (K_II^s)⁻¹ − Φ_s Ω_s⁻² Φ_sᵀ       (Craig & Kurdila §14.5 applied to the fixed-interface
// component), local to the component; expand(..., with residual load) adds it.
//
// Every matrix here is built once; nothing is allocated by value_at().
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <span>
#include <utility>
#include <vector>

#include "fem/model.hpp"

namespace railcosim::fem {

// The boundary nodes by the rule of docs/modal-solver.md "Component-mode synthesis": every node a
// bar, a spring-damper or a lumped mass attaches to, every node with some (not all) of its DOFs
// constrained, and every node where the beams do not continue as a chain (beam degree ≠ 2: a
// wire's end, a junction such as a stitch wire's or an arm's attachment). What remains interior
// are the inner nodes of beam chains: wire segments between clamps.
std::vector<char> cms_boundary_nodes(const FeModel& model);

// The free DOFs of the given nodes (every free DOF of each), sorted.
std::vector<int> free_dofs_of_nodes(const FeSystem& sys, const std::vector<char>& node_is_boundary);

struct CmsOptions {
    double cutoff_hz = 0.0;            // fixed-interface modes kept below this (0: none, a Guyan reduction)
    int max_component_dofs = 2000;     // a larger component is refused (the dense eigenproblem is O(n³))
};

struct CmsComponent {
    std::vector<int> interior;     // free DOFs, sorted
    std::vector<int> boundary;     // its bounding boundary free DOFs B_s, sorted
    std::vector<int> boundary_r;   // their reduced indices
    Eigen::MatrixXd psi;           // interior × boundary: −K_II⁻¹ K_IB
    Eigen::MatrixXd phi;           // interior × kept modes, M_II-orthonormal
    Eigen::VectorXd omega_rad_s;   // kept modes' circular frequencies
    int first_mode = 0;            // reduced index of its first modal coordinate
    Eigen::LLT<Eigen::MatrixXd> kii;  // K_II = L Lᵀ, for the residual flexibility
    double highest_computed_hz = 0.0; // the component's highest fixed-interface frequency
};

class CraigBampton {
public:
    // boundary: free DOFs kept physical (sorted or not; duplicates ignored). sys must outlive this.
    CraigBampton(const FeSystem& sys, std::span<const int> boundary, const CmsOptions& options);

    int full_size() const { return n_; }
    int size() const { return reduced_.n; }
    int boundary_size() const { return nb_; }
    int modes() const { return reduced_.n - nb_; }
    int components() const { return static_cast<int>(comps_.size()); }
    const std::vector<CmsComponent>& component_list() const { return comps_; }
    int largest_component_dofs() const;
    // The reduced system: n, M, C, K, f_const (dof_of, full_of and the support rows are empty). Any
    // integrator that reads only those (fem::Newmark) runs on it.
    const FeSystem& reduced() const { return reduced_; }
    // T (n × n_r), explicit, for tests and the map of loads.
    const SparseMatrix& transformation() const { return T_; }
    double seconds() const { return seconds_; }  // CPU time of the reduction (process clock; single-threaded)

    // Reduced index of a boundary free DOF, −1 for an interior one.
    int reduced_of(int free_dof) const { return red_of_[static_cast<std::size_t>(free_dof)]; }
    // Component of an interior free DOF (−1 for a boundary one) and its index within it.
    int component_of(int free_dof) const { return comp_of_[static_cast<std::size_t>(free_dof)]; }

    // d = T x (+ R f_I when residual_load is given: the static part of the truncated modes under
    // that full-size load).
    void expand(const Eigen::VectorXd& x, Eigen::VectorXd& d, const Eigen::VectorXd* residual_load = nullptr) const;
    // One row of T times x: the displacement of free DOF k.
    double value_at(int free_dof, const Eigen::VectorXd& x) const;
    // Tᵀ b for a sparse load (free DOF, value): appended to out as (reduced index, value), summed.
    void reduce_load(std::span<const std::pair<int, double>> b, std::vector<std::pair<int, double>>& out) const;
    Eigen::VectorXd reduce_load(const Eigen::VectorXd& f) const { return T_.transpose() * f; }
    // R_s b for interior load entries of one component (free DOF, value), as a full-size vector
    // added to d (entries on boundary DOFs contribute nothing: R is zero there).
    void add_residual(std::span<const std::pair<int, double>> b, Eigen::VectorXd& d) const;

private:
    const FeSystem& sys_;
    int n_ = 0, nb_ = 0;
    std::vector<int> red_of_, comp_of_, local_of_;
    std::vector<CmsComponent> comps_;
    FeSystem reduced_;
    SparseMatrix T_;
    Eigen::SparseMatrix<double, Eigen::RowMajor, int> T_rows_;
    double seconds_ = 0.0;
};

}  // namespace railcosim::fem
