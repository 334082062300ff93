// Closed-form checks of the pantograph–catenary contact (src/contact/pantograph_contact.hpp),
// thesis §7.1, Eq. 7.1–7.10 and Eq. 11.11.
//
// Model: one straight wire of 5 beams of 2 m, in the horizontal plane at height 5.3 m, heading
// 30° from world x (so world and local frames differ), pinned at its ends. The strip lies across
// the wire, horizontal, normal n = +z.
#include "contact/pantograph_contact.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "fem/model.hpp"

using namespace railcosim;
using contact::ContactLaw;
using contact::ContactMemory;
using contact::ContactResult;
using contact::StripState;
using contact::WireContact;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

const double kHeading = std::numbers::pi / 6.0;
const Vector3d kDir(std::cos(kHeading), std::sin(kHeading), 0.0);   // along the wire
const Vector3d kLat(-std::sin(kHeading), std::cos(kHeading), 0.0);  // across, in plan
const Vector3d kP0(1.0, 2.0, 5.3);                                  // first node
constexpr double kLe = 2.0;                                         // element length
constexpr int kElements = 5;
constexpr double kRadius = 0.0069;                                  // sqrt(150 mm² / π)
constexpr double kStripLength = 1.2;

struct WireFixture {
    fem::FeModel model;
    fem::FeSystem sys;
    std::vector<int> chain;
};

WireFixture make_wire() {
    WireFixture w;
    fem::BeamSection sec;
    sec.EA = 18e6;
    sec.EIy = sec.EIz = 195.0;
    sec.GJ = 195.0;
    sec.mass_per_length = 1.35;
    for (int i = 0; i <= kElements; ++i) w.model.add_node(kP0 + (kLe * i) * kDir);
    for (int e = 0; e < kElements; ++e) {
        fem::Beam b;
        b.i = e;
        b.j = e + 1;
        b.section = sec;
        b.tension_N = 20000.0;
        w.model.beams.push_back(b);
        w.chain.push_back(e);
    }
    w.model.constraints.push_back({0, {true, true, true, true, false, false}});
    w.model.constraints.push_back(fem::Constraint::pinned(kElements));
    w.sys = fem::assemble(w.model);
    return w;
}

// Strip across the wire at arc length s along it; its surface at height z_surface; centre shifted
// across the track by `offset` (the wire then meets the strip at λ = l/2 − offset from end a).
StripState strip_at(double s, double z_surface, double offset = 0.0, double angle = 0.0) {
    const Vector3d along = std::cos(angle) * kLat + std::sin(angle) * kDir;
    Vector3d c = kP0 + s * kDir + offset * along;
    c.z() = z_surface;
    StripState st;
    st.p_a_W = c - 0.5 * kStripLength * along;
    st.p_b_W = c + 0.5 * kStripLength * along;
    st.v_a_W = st.v_b_W = Vector3d::Zero();
    st.n_W = Vector3d::UnitZ();
    return st;
}

ContactLaw penalty(double K) {
    ContactLaw law;
    law.kind = ContactLaw::Kind::Penalty;
    law.stiffness = K;
    return law;
}

}  // namespace

// (a) Search (Eq. 7.5–7.6): the element containing the strip's position, ξ = (s − s_i)/L_e.
TEST(Contact, SearchFindsElementAndXi) {
    const WireFixture w = make_wire();
    const WireContact wc(w.model, w.sys, w.chain, kRadius, penalty(5e4));
    const VectorXd zero = VectorXd::Zero(w.sys.n);
    for (double s : {0.3, 3.3, 5.999, 6.001, 9.7}) {
        const int expected = static_cast<int>(std::floor(s / kLe));
        for (int start : {-1, 0, 4}) {  // the result must not depend on where the search starts
            ContactMemory mem;
            mem.last_element = start;
            const ContactResult r = wc.evaluate(zero, zero, strip_at(s, 5.3 - 0.1), mem);
            ASSERT_TRUE(r.element_found) << s;
            EXPECT_EQ(r.element, expected) << s;
            EXPECT_NEAR(r.xi, (s - expected * kLe) / kLe, 1e-12) << s;
            // c on the undeformed centreline (Eq. 7.4), d on the strip under it (Eq. 7.7).
            EXPECT_NEAR((r.p_wire_W - (kP0 + s * kDir)).norm(), 0.0, 1e-12) << s;
            EXPECT_NEAR(r.lambda_m, 0.5 * kStripLength, 1e-12);
            EXPECT_NEAR((r.p_strip_W - (r.p_wire_W - 0.1 * Vector3d::UnitZ())).norm(), 0.0, 1e-12);
        }
    }
    // Off-centre and oblique strips: λ is the distance from end a to the crossing point.
    {
        const ContactResult r = wc.evaluate(zero, zero, strip_at(3.3, 5.2, 0.25), {});
        ASSERT_TRUE(r.element_found);
        EXPECT_NEAR(r.lambda_m, 0.5 * kStripLength - 0.25, 1e-12);
        EXPECT_NEAR(r.xi, 0.65, 1e-12);
    }
    {
        // Strip rotated by 20° in plan about its centre on the wire: the crossing is still the centre.
        const ContactResult r = wc.evaluate(zero, zero, strip_at(3.3, 5.2, 0.0, 20.0 * std::numbers::pi / 180.0), {});
        ASSERT_TRUE(r.element_found);
        EXPECT_EQ(r.element, 1);
        EXPECT_NEAR(r.xi, 0.65, 1e-12);
        EXPECT_NEAR(r.lambda_m, 0.5 * kStripLength, 1e-12);
    }
}

// (b) Eq. 7.10: N(ξ)ᵀ f_n n is statically equivalent to the point force at c: same resultant and
// same moment about any point (Hermite shape functions reproduce rigid motions exactly).
TEST(Contact, NodalForcesAreStaticallyEquivalentToThePointForce) {
    const WireFixture w = make_wire();
    const double K = 5e4, delta = 2e-3;
    const WireContact wc(w.model, w.sys, w.chain, kRadius, penalty(K));
    const VectorXd zero = VectorXd::Zero(w.sys.n);
    for (double s : {2.0 + 0.37 * kLe, 7.9, 0.05}) {
        const ContactResult r = wc.evaluate(zero, zero, strip_at(s, 5.3 - kRadius + delta), {});
        ASSERT_TRUE(r.in_contact);
        const Vector3d F = r.force_N * Vector3d::UnitZ();
        const int e = r.element;
        const Vector3d pi = kP0 + (kLe * e) * kDir, pj = kP0 + (kLe * (e + 1)) * kDir;
        const Vector3d fi = r.nodal_forces.segment<3>(0), mi = r.nodal_forces.segment<3>(3);
        const Vector3d fj = r.nodal_forces.segment<3>(6), mj = r.nodal_forces.segment<3>(9);
        EXPECT_NEAR((fi + fj - F).norm(), 0.0, 1e-10 * r.force_N) << s;
        for (const Vector3d& q : {Vector3d(7.0, -3.0, 1.0), Vector3d(Vector3d::Zero()), pi}) {
            const Vector3d m = (pi - q).cross(fi) + mi + (pj - q).cross(fj) + mj;
            const Vector3d m_exact = (r.p_wire_W - q).cross(F);
            EXPECT_NEAR((m - m_exact).norm(), 0.0, 1e-10 * r.force_N * 10.0) << s;
        }
        // The moments are not trivially zero (interior point: Hermite end moments).
        if (r.xi > 0.1 && r.xi < 0.9) {
            EXPECT_GT(mi.norm(), 1e-3 * r.force_N);
        }
        // DOFs are those of the element's nodes.
        const auto dofs = fem::beam_free_dofs(w.sys, w.model.beams[static_cast<std::size_t>(e)]);
        for (int k = 0; k < 12; ++k) EXPECT_EQ(r.dofs[static_cast<std::size_t>(k)], dofs[static_cast<std::size_t>(k)]);
    }
}

// (c) Penalty law, Eq. 7.9: f_n = K δ for δ > 0, 0 for a gap; δ = −(n·(r_c − r_d) − r_cw).
TEST(Contact, PenaltyForceIsStiffnessTimesPenetration) {
    const WireFixture w = make_wire();
    const double K = 5e4;
    const WireContact wc(w.model, w.sys, w.chain, kRadius, penalty(K));
    const VectorXd zero = VectorXd::Zero(w.sys.n);
    {
        const ContactResult r = wc.evaluate(zero, zero, strip_at(3.3, 5.3 - kRadius + 2e-3), {});
        EXPECT_TRUE(r.in_contact);
        EXPECT_NEAR(r.penetration_m, 2e-3, 1e-12);
        EXPECT_NEAR(r.force_N, K * 2e-3, 1e-7);
    }
    {
        const ContactResult r = wc.evaluate(zero, zero, strip_at(3.3, 5.3 - kRadius - 1e-3), {});
        EXPECT_TRUE(r.element_found);
        EXPECT_FALSE(r.in_contact);
        EXPECT_NEAR(r.penetration_m, -1e-3, 1e-12);
        EXPECT_EQ(r.force_N, 0.0);
        EXPECT_EQ(r.nodal_forces.norm(), 0.0);
    }
    // The deformed wire (Eq. 7.3): a rigid drop of element 1 by 10 mm adds 10 mm of penetration;
    // a slope θ at node i bends it by N2(ξ)·θ = L(ξ − 2ξ² + ξ³)θ (cubic Hermite).
    {
        VectorXd d = VectorXd::Zero(w.sys.n);
        d[w.sys.free_dof(1, 2)] = -0.01;
        d[w.sys.free_dof(2, 2)] = -0.01;
        const ContactResult r = wc.evaluate(d, zero, strip_at(3.3, 5.3 - kRadius + 2e-3), {});
        EXPECT_NEAR(r.penetration_m, 12e-3, 1e-12);
        EXPECT_NEAR(r.force_N, K * 12e-3, 1e-7);
    }
    {
        VectorXd d = VectorXd::Zero(w.sys.n);
        const double theta = 0.01;
        // Rotation vector θ (kDir × z): the wire's slope dz/ds at node 1 becomes +θ.
        const Vector3d rot = theta * kDir.cross(Vector3d::UnitZ());
        for (int k = 0; k < 3; ++k) d[w.sys.free_dof(1, 3 + k)] = rot[k];
        const double xi = 0.65;
        const double uz = kLe * (xi - 2 * xi * xi + xi * xi * xi) * theta;
        const ContactResult r = wc.evaluate(d, zero, strip_at(3.3, 5.3 - kRadius - 1e-3), {});
        EXPECT_NEAR(r.p_wire_W.z() - 5.3, uz, 1e-12);
        EXPECT_NEAR(r.penetration_m, -1e-3 - uz, 1e-12);
    }
    // Penetration rate: the strip rising at 0.1 m/s under a wire at rest closes the gap at 0.1 m/s.
    {
        StripState st = strip_at(3.3, 5.3 - kRadius + 2e-3);
        st.v_a_W = st.v_b_W = 0.1 * Vector3d::UnitZ();
        const ContactResult r = wc.evaluate(zero, zero, st, {});
        EXPECT_NEAR(r.penetration_rate, 0.1, 1e-12);
        EXPECT_NEAR(r.force_N, K * 2e-3, 1e-7);  // penalty: no rate dependence
    }
}

// (d) Hertz law with hysteresis damping, Eq. 11.11 (Lankarani–Nikravesh):
// f_n = K δⁿ [1 + 3(1 − e²)/4 · δ̇/δ̇⁽⁻⁾]; for e = 1 it is K δⁿ.
TEST(Contact, HertzLaw) {
    ContactLaw law;
    law.kind = ContactLaw::Kind::Hertz;
    law.stiffness = 1.5e5;
    law.exponent = 1.5;
    law.restitution = 1.0;
    const double delta = 3e-3;
    const double f_elastic = 1.5e5 * std::pow(delta, 1.5);
    EXPECT_NEAR(contact::contact_force(law, delta, 0.7, 0.2), f_elastic, 1e-12 * f_elastic);
    EXPECT_EQ(contact::contact_force(law, -1e-4, 0.7, 0.2), 0.0);

    const WireFixture w = make_wire();
    const WireContact wc(w.model, w.sys, w.chain, kRadius, law);
    const VectorXd zero = VectorXd::Zero(w.sys.n);
    const ContactResult r = wc.evaluate(zero, zero, strip_at(5.5, 5.3 - kRadius + delta), {});
    ASSERT_TRUE(r.in_contact);
    EXPECT_NEAR(r.force_N, f_elastic, 1e-9 * f_elastic);

    law.restitution = 0.8;
    const double v0 = 0.2, rate = 0.05;
    EXPECT_NEAR(contact::contact_force(law, delta, rate, v0), f_elastic * (1.0 + 0.75 * (1.0 - 0.64) * rate / v0),
                1e-12 * f_elastic);
    // Separating fast: the damping term would make the force negative; clamped at 0.
    EXPECT_EQ(contact::contact_force(law, delta, -10.0, v0), 0.0);
}

// (e) A strip whose line does not reach the wire gives element_found == false.
TEST(Contact, StripMissingTheWireFindsNoElement) {
    const WireFixture w = make_wire();
    const WireContact wc(w.model, w.sys, w.chain, kRadius, penalty(5e4));
    const VectorXd zero = VectorXd::Zero(w.sys.n);
    // Strip entirely to one side of the wire (would meet it at λ = −0.1 m).
    {
        const ContactResult r = wc.evaluate(zero, zero, strip_at(3.3, 5.3, 0.7), {});
        EXPECT_FALSE(r.element_found);
        EXPECT_FALSE(r.in_contact);
        EXPECT_EQ(r.force_N, 0.0);
    }
    // Beyond either end of the wire.
    EXPECT_FALSE(wc.evaluate(zero, zero, strip_at(10.5, 5.3), {}).element_found);
    EXPECT_FALSE(wc.evaluate(zero, zero, strip_at(-0.5, 5.3), {}).element_found);
    // Strip parallel to the wire.
    EXPECT_FALSE(wc.evaluate(zero, zero, strip_at(3.3, 5.3, 0.3, std::numbers::pi / 2), {}).element_found);
}

TEST(Contact, CommitRemembersElementAndApproachSpeed) {
    const WireFixture w = make_wire();
    const WireContact wc(w.model, w.sys, w.chain, kRadius, penalty(5e4));
    const VectorXd zero = VectorXd::Zero(w.sys.n);
    StripState st = strip_at(7.1, 5.3 - kRadius + 1e-3);
    st.v_a_W = st.v_b_W = 0.3 * Vector3d::UnitZ();
    ContactMemory mem;
    ContactResult r = wc.evaluate(zero, zero, st, mem);
    WireContact::commit(r, mem);
    EXPECT_EQ(mem.last_element, 3);
    EXPECT_TRUE(mem.was_in_contact);
    EXPECT_NEAR(mem.approach_speed, 0.3, 1e-12);
    // Still in contact at a different rate: the approach speed of this contact is kept.
    st.v_a_W = st.v_b_W = 0.1 * Vector3d::UnitZ();
    r = wc.evaluate(zero, zero, st, mem);
    WireContact::commit(r, mem);
    EXPECT_NEAR(mem.approach_speed, 0.3, 1e-12);
}

// A wire beyond the strip's end: no contact (evaluate), but locate() finds where the strip's line,
// extended, crosses it — λ < 0 beyond end a, > l beyond end b — which is how a wire that left the
// strip sideways is reported. The memory remembers whether the wire was over and pressed into the strip.
TEST(Contact, LocateFindsAWireBeyondTheStripEnds) {
    const WireFixture w = make_wire();
    const WireContact wc(w.model, w.sys, w.chain, kRadius, penalty(5e4));
    const VectorXd zero = VectorXd::Zero(w.sys.n);
    const double pressed = 5.3 - kRadius + 1e-3;  // 1 mm into the wire
    for (double offset : {0.8, -0.75}) {  // strip centre shifted across: the wire at λ = l/2 − offset
        const StripState st = strip_at(3.3, pressed, offset);
        const ContactResult r = wc.evaluate(zero, zero, st, {});
        EXPECT_FALSE(r.element_found) << offset;
        EXPECT_EQ(r.force_N, 0.0);
        const ContactResult l = wc.locate(zero, st, {});
        ASSERT_TRUE(l.element_found) << offset;
        EXPECT_NEAR(l.lambda_m, 0.5 * kStripLength - offset, 1e-12) << offset;
        EXPECT_NEAR((l.p_wire_W - (kP0 + 3.3 * kDir)).norm(), 0.0, 1e-12);
        EXPECT_NEAR(l.penetration_m, 1e-3, 1e-12);  // geometry only: no force
        EXPECT_EQ(l.force_N, 0.0);
        EXPECT_FALSE(l.in_contact);
    }
    // Within the strip locate() agrees with evaluate().
    const StripState on = strip_at(3.3, pressed, 0.25);
    const ContactResult r = wc.evaluate(zero, zero, on, {});
    const ContactResult l = wc.locate(zero, on, {});
    ASSERT_TRUE(r.in_contact);
    EXPECT_EQ(l.element, r.element);
    EXPECT_NEAR(l.lambda_m, r.lambda_m, 1e-15);
    // Past the wire's ends (strip line parallel to nothing it crosses): nowhere.
    EXPECT_FALSE(wc.locate(zero, strip_at(12.5, pressed), {}).element_found);
    // Memory: over and pressed into the strip, then off it.
    ContactMemory mem;
    WireContact::commit(r, mem);
    EXPECT_TRUE(mem.was_over_strip);
    EXPECT_TRUE(mem.was_penetrating);
    EXPECT_TRUE(mem.was_in_contact);
    WireContact::commit(wc.evaluate(zero, zero, strip_at(3.3, pressed, 0.8), mem), mem);
    EXPECT_FALSE(mem.was_over_strip);
    EXPECT_FALSE(mem.was_penetrating);
    EXPECT_EQ(mem.last_element, r.element);  // the search still starts where the wire was
}

// locate() looks only within WireContact's search reach (50 m in the strip plane): a wire whose
// crossing with the strip's extended line lies 40 m from the strip is found, one 60 m away is not
// (it is no wire that can have left this strip). evaluate() is unaffected: its crossing must lie
// on the strip.
TEST(Contact, LocateLooksWithinTheSearchReach) {
    const WireFixture w = make_wire();
    const WireContact wc(w.model, w.sys, w.chain, kRadius, penalty(5e4));
    const VectorXd zero = VectorXd::Zero(w.sys.n);
    const double pressed = 5.3 - kRadius + 1e-3;
    const ContactResult near = wc.locate(zero, strip_at(3.3, pressed, 40.0), {});
    ASSERT_TRUE(near.element_found);
    EXPECT_NEAR(near.lambda_m, 0.5 * kStripLength - 40.0, 1e-9);
    EXPECT_FALSE(wc.locate(zero, strip_at(3.3, pressed, 60.0), {}).element_found);
    EXPECT_FALSE(wc.evaluate(zero, zero, strip_at(3.3, pressed, 40.0), {}).element_found);
}
