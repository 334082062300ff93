#include "contact/pantograph_contact.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "fem/elements.hpp"

namespace railcosim::contact {

double contact_force(const ContactLaw& law, double delta, double delta_rate, double approach_speed) {
    if (delta <= 0.0) return 0.0;
    if (law.kind == ContactLaw::Kind::Penalty) return law.stiffness * delta;             // Eq. 7.9
    if (std::isinf(approach_speed)) return law.stiffness * std::pow(delta, law.exponent);  // no impact: elastic
    const double v0 = std::max(std::abs(approach_speed), 1e-3);
    const double factor = 1.0 + 0.75 * (1.0 - law.restitution * law.restitution) * delta_rate / v0;  // Eq. 11.11
    return law.stiffness * std::pow(delta, law.exponent) * std::max(factor, 0.0);
}

double contact_force_slope(const ContactLaw& law, double delta) {
    if (delta <= 0.0) return 0.0;
    if (law.kind == ContactLaw::Kind::Penalty) return law.stiffness;
    return law.stiffness * law.exponent * std::pow(delta, law.exponent - 1.0);
}

WireContact::WireContact(const fem::FeModel& model, const fem::FeSystem& sys, std::vector<int> beam_chain,
                         double wire_radius_m, ContactLaw law)
    : sys_(sys), chain_(std::move(beam_chain)), radius_(wire_radius_m), law_(law) {
    elements_.reserve(chain_.size());
    for (int b : chain_) {
        const fem::Beam& beam = model.beams[static_cast<std::size_t>(b)];
        Element e;
        e.beam = b;
        e.dofs = fem::beam_free_dofs(sys, beam);
        e.p_i0 = model.nodes[static_cast<std::size_t>(beam.i)].p0_W;
        e.p_j0 = model.nodes[static_cast<std::size_t>(beam.j)].p0_W;
        e.L = (e.p_j0 - e.p_i0).norm();
        e.R_WL = fem::beam_local_frame(e.p_i0, e.p_j0, beam.v_ref_W);
        e.mid0 = 0.5 * (e.p_i0 + e.p_j0);
        elements_.push_back(e);
    }
}

namespace {
Eigen::Vector3d node_disp(const std::array<int, 12>& dofs, const Eigen::VectorXd& d, int offset) {
    Eigen::Vector3d u;
    for (int k = 0; k < 3; ++k) {
        const int a = dofs[static_cast<std::size_t>(offset + k)];
        u[k] = a >= 0 ? d[a] : 0.0;
    }
    return u;
}
Eigen::Matrix<double, 12, 1> gather(const std::array<int, 12>& dofs, const Eigen::VectorXd& d) {
    Eigen::Matrix<double, 12, 1> x;
    for (int k = 0; k < 12; ++k) x[k] = dofs[static_cast<std::size_t>(k)] >= 0 ? d[dofs[static_cast<std::size_t>(k)]] : 0.0;
    return x;
}
}  // namespace

// Intersection of the (deformed) element chord i–j with the strip line a–b, both projected on the
// plane normal to the strip normal n (the thesis uses the world xy plane, Eq. 7.5; on canted track
// the strip plane is the right one). Returns ξ on the element and λ along the strip from a.
bool WireContact::intersect(const Element& e, const Eigen::VectorXd& d, const StripState& s, bool within_strip,
                            double& xi, double& lambda) const {
    const Eigen::Vector3d& n = s.n_W;
    auto project = [&](const Eigen::Vector3d& p) { return Eigen::Vector3d(p - n.dot(p) * n); };
    const Eigen::Vector3d pi = project(e.p_i0 + node_disp(e.dofs, d, 0));
    const Eigen::Vector3d pj = project(e.p_j0 + node_disp(e.dofs, d, 6));
    const Eigen::Vector3d pa = project(s.p_a_W), pb = project(s.p_b_W);
    const Eigen::Vector3d u = pj - pi, w = pb - pa, r = pa - pi;
    // Solve pi + ξ u = pa + μ w in the plane: 2×2 system via cross products with n.
    const double denom = n.dot(u.cross(w));
    if (std::abs(denom) < 1e-14 * u.norm() * w.norm()) return false;  // parallel
    xi = n.dot(r.cross(w)) / denom;
    const double mu = n.dot(r.cross(u)) / denom;
    lambda = mu * (s.p_b_W - s.p_a_W).norm();
    // 1 mm of tolerance along the wire, so that a strip exactly over a node, or over a wire end
    // that the static load has pulled back by a fraction of a millimetre, is found (xi is clamped).
    const double eps = 1e-3 / e.L;
    if (xi < -eps || xi > 1.0 + eps) return false;
    if (within_strip && (mu < 0.0 || mu > 1.0)) return false;
    xi = std::clamp(xi, 0.0, 1.0);
    return true;
}

int WireContact::search(const Eigen::VectorXd& d, const StripState& strip, const ContactMemory& memory,
                        bool within_strip, double& xi, double& lambda) const {
    const int ne = static_cast<int>(elements_.size());
    // Elements whose undeformed midpoint lies, in the strip plane, farther from the strip centre
    // than their half length plus kSearchReach cannot reach the strip (wire displacements in that
    // plane are centimetres) and are skipped before the exact test. Without this, a wire that is
    // nowhere over the strip (a section the pantograph has not reached) costs an exact test of every
    // element at every evaluation. The order of the tests is unchanged, so the element found is too.
    const Eigen::Vector3d& n = strip.n_W;
    const Eigen::Vector3d centre = 0.5 * (strip.p_a_W + strip.p_b_W);
    const double reach = 0.5 * (strip.p_b_W - strip.p_a_W).norm() + kSearchReach;
    auto may_reach = [&](const Element& e) {
        Eigen::Vector3d r = e.mid0 - centre;
        r -= n.dot(r) * n;
        const double limit = 0.5 * e.L + reach;
        return r.squaredNorm() <= limit * limit;
    };
    // Local search outwards from the last element: the strip moves at most a few elements per step.
    const int start = memory.last_element >= 0 ? memory.last_element : 0;
    for (int off = 0; off < ne; ++off) {
        for (int sgn : {1, -1}) {
            const int k = start + sgn * off;
            if (k < 0 || k >= ne || (off == 0 && sgn < 0)) continue;
            const Element& e = elements_[static_cast<std::size_t>(k)];
            if (may_reach(e) && intersect(e, d, strip, within_strip, xi, lambda)) return k;
        }
    }
    return -1;
}

const WireContact::Element* WireContact::find(const Eigen::VectorXd& d, const StripState& strip,
                                              const ContactMemory& memory, bool within_strip, ContactResult& r,
                                              Eigen::Matrix<double, 3, 12>& N) const {
    double xi = 0.0, lambda = 0.0;
    const int found = search(d, strip, memory, within_strip, xi, lambda);
    if (found < 0) return nullptr;
    const Element& e = elements_[static_cast<std::size_t>(found)];
    r.element_found = true;
    r.element = found;
    r.xi = xi;
    r.lambda_m = lambda;
    r.dofs = e.dofs;
    N = fem::beam_translation_shape_world(xi, e.L, e.R_WL);
    const Eigen::Vector3d p_c0 = e.p_i0 + xi * (e.p_j0 - e.p_i0);  // Eq. 7.4
    r.p_wire_W = p_c0 + N * gather(e.dofs, d);                      // Eq. 7.3
    return &e;
}

ContactResult WireContact::evaluate(const Eigen::VectorXd& d, const Eigen::VectorXd& v, const StripState& strip,
                                    const ContactMemory& memory) const {
    ContactResult r;
    Eigen::Matrix<double, 3, 12> N;
    const Element* found = find(d, strip, memory, true, r, N);
    if (!found) return r;
    const double lambda = r.lambda_m;
    const Eigen::Vector3d v_c = N * gather(found->dofs, v);
    const Eigen::Vector3d ab = strip.p_b_W - strip.p_a_W;
    const double len = ab.norm();
    const double mu = std::clamp(lambda / len, 0.0, 1.0);
    r.p_strip_W = strip.p_a_W + mu * ab;                                                 // Eq. 7.7
    const Eigen::Vector3d v_d = strip.v_a_W + mu * (strip.v_b_W - strip.v_a_W);
    const Eigen::Vector3d& n = strip.n_W;
    const double gap = n.dot(r.p_wire_W - r.p_strip_W) - radius_;
    r.penetration_m = -gap;
    r.penetration_rate = -n.dot(v_c - v_d);
    const double v0 = memory.was_in_contact ? memory.approach_speed : r.penetration_rate;
    r.force_N = contact_force(law_, r.penetration_m, r.penetration_rate, v0);
    r.in_contact = r.force_N > 0.0;
    r.nodal_forces = N.transpose() * (r.force_N * n);                                    // Eq. 7.10
    return r;
}

ContactResult WireContact::locate(const Eigen::VectorXd& d, const StripState& strip, const ContactMemory& memory) const {
    ContactResult r;
    Eigen::Matrix<double, 3, 12> N;
    if (!find(d, strip, memory, false, r, N)) return r;  // r.lambda_m signed: < 0 beyond end a, > l beyond b
    const double lambda = r.lambda_m;
    const Eigen::Vector3d ab = strip.p_b_W - strip.p_a_W;
    r.p_strip_W = strip.p_a_W + (lambda / ab.norm()) * ab;                               // on the line a–b, extended
    r.penetration_m = -(strip.n_W.dot(r.p_wire_W - r.p_strip_W) - radius_);
    return r;
}

void WireContact::commit(const ContactResult& r, ContactMemory& m) {
    if (r.element_found) m.last_element = r.element;
    if (r.in_contact && !m.was_in_contact) m.approach_speed = r.penetration_rate;
    m.was_in_contact = r.in_contact;
    m.was_over_strip = r.element_found;
    m.was_penetrating = r.element_found && r.penetration_m > 0.0;
}

}  // namespace railcosim::contact
