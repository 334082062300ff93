// Catenary layout on general track (thesis §16.3): masts, span lengths and staggers from layout
// rules against curve radius (Table 16.1 form), pull-off / push-off steady arms from the lateral
// force, and the initialised contact wire at its design position (Eq. 16.1–16.3) in curves.
//
// The catenary is the benchmark catenary of examples/curve-insertion/ (data file §1); the tracks
// are built here from segments.
#include "models/catenary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/case.hpp"
#include "core/error.hpp"
#include "fem/nonlinear.hpp"
#include "fem/solver.hpp"
#include "geometry/curved_track.hpp"
#include "io/case_loader.hpp"

using namespace railcosim;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

const Case& curve_case() {
    static const Case c = io::load_case(std::string(RAILCOSIM_SOURCE_DIR) + "/examples/curve-insertion/r4000.yaml");
    return c;
}

// Straight 200 m, clothoid 150 m to R, arc 600 m, all turning left with 150 mm cross level.
geometry::CurvedTrack left_curve(double R) {
    using K = geometry::Segment::Kind;
    const double cant = -geometry::cant_from_cross_level(0.15, 1.5);  // left curve: right rail raised
    return geometry::CurvedTrack::from_segments(
        {{K::Straight, 200.0, 0.0, 0.0, 0.0}, {K::Clothoid, 150.0, 1.0 / R, cant, 0.0}, {K::Arc, 600.0, 1.0 / R, cant, 0.0}});
}

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Static {
    fem::FeSystem sys;
    VectorXd d;
};

Static solve_static(const models::CatenaryModel& m) {
    Static s;
    s.sys = fem::assemble(m.fe);
    const fem::FactorisedSpd K(s.sys.K);
    s.d = fem::solve_static(m.fe, s.sys, K, VectorXd::Zero(s.sys.n)).d;
    return s;
}

Vector3d loaded_position(const models::CatenaryModel& m, const Static& st, int node) {
    return m.fe.nodes[static_cast<std::size_t>(node)].p0_W + fem::node_translation(st.sys, st.d, node);
}

}  // namespace

// Rules in the form of Table 16.1 (catenary A): the spans shorten where the rules say, every span
// is the longest the tightest radius along it allows (a multiple of span_step), and each support's
// stagger is b1/b2 of its radius band, + towards the outside of the curve.
TEST(CatenaryLayout, SpansAndStaggersFollowTheRulesForEachRadiusBand) {
    CatenaryConfig c = curve_case().catenary;
    c.spans = 16;
    c.ends.entry_spans = c.ends.exit_spans = 1;
    c.layout.rules = {{0.0, 55.0, 0.2, -0.2}, {3000.0, 52.0, 0.2, 0.05}, {1000.0, 45.0, 0.3, 0.3}};
    c.layout.span_step = 1.0;
    const geometry::CurvedTrack track = left_curve(1000.0);
    const models::CatenaryModel m = models::build_catenary(c, track);
    ASSERT_EQ(m.support_s.size(), static_cast<std::size_t>(c.spans + 3));
    auto radius = [&](double s) {
        const double k = track.frame(s).curvature;
        return k == 0.0 ? kInf : 1.0 / std::abs(k);
    };
    auto rule = [&](double R) -> const LayoutRuleConfig& {
        // Each row covers the radii above the next smaller row, up to its own.
        return R > 3000.0 * (1 + 1e-9) ? c.layout.rules[0] : R > 1000.0 * (1 + 1e-9) ? c.layout.rules[1] : c.layout.rules[2];
    };
    // A span's limit at radius R (docs/user-guide.md §2.3.1): the max_span of R's row and of the
    // next tighter row, whichever is shorter — 55 m on straight track, 52 m above 3000 m, 45 m below.
    auto span_limit = [&](double R) { return R == kInf ? 55.0 : R > 3000.0 * (1 + 1e-9) ? 52.0 : 45.0; };
    auto tightest_limit = [&](double a, double len) {
        double l = 1e300;
        for (int i = 0; i <= 400; ++i) l = std::min(l, span_limit(radius(a + len * i / 400.0)));
        return l;
    };
    int shortened = 0;
    for (std::size_t k = 0; k + 1 < m.support_s.size(); ++k) {
        const double a = m.support_s[k], b = m.support_s[k + 1];
        if (k < static_cast<std::size_t>(c.ends.entry_spans)) continue;  // entry span: laid backwards
        // The span is within every radius's limit along it, and the longest such: one metre more
        // would exceed the limit somewhere along the longer span.
        EXPECT_LE(b - a, tightest_limit(a, b - a) + 1e-9) << "span " << k << " at " << a << " m";
        EXPECT_NEAR(std::fmod(b - a, 1.0), 0.0, 1e-9) << "span " << k;
        EXPECT_GT(b - a + 1.0, tightest_limit(a, b - a + 1.0)) << "span " << k << " could be 1 m longer";
        if (b - a < 55.0 - 1e-9) ++shortened;
    }
    EXPECT_GT(shortened, 8) << "the 1000 m curve must shorten the spans";
    // Staggers: b1 at the even supports, b2 at the odd ones, + outside = −η in a left curve, and the
    // straight part keeps the phase of the curve ahead.
    ASSERT_EQ(m.steady_arms.size(), m.support_s.size());
    for (std::size_t k = 0; k < m.steady_arms.size(); ++k) {
        const models::SteadyArmInfo& a = m.steady_arms[k];
        const LayoutRuleConfig& r = rule(radius(a.s_m));
        const double b_out = k % 2 == 0 ? r.b1 : r.b2;
        EXPECT_NEAR(a.stagger_m, -b_out, 1e-12) << "support " << k << " at " << a.s_m << " m";
        EXPECT_EQ(a.radius_m, radius(a.s_m));
        EXPECT_FALSE(a.mast_left) << "masts outside a left curve stand on the right";
    }
}

// The steady arm is pull-off when the contact wire pulls it away from the mast. Independent check:
// the horizontal resultant of the wire tension at a support is T (u_next − u_prev), with u the unit
// chords of the adjacent spans; the arm must supply its opposite.
TEST(CatenaryLayout, SteadyArmsArePullOffOrPushOffAsTheLateralForceDictates) {
    CatenaryConfig c = curve_case().catenary;
    c.spans = 14;
    const geometry::CurvedTrack track = left_curve(2000.0);
    const models::CatenaryModel m = models::build_catenary(c, track);
    const double h = c.contact_wire_height, T = c.contact_wire.tension;
    int pull = 0, push = 0;
    for (std::size_t k = 1; k + 1 < m.steady_arms.size(); ++k) {
        const models::SteadyArmInfo& a = m.steady_arms[k];
        auto at = [&](std::size_t i) {
            return track.frame(m.support_s[i]).to_world({0.0, m.steady_arms[i].stagger_m, h});
        };
        const Vector3d u_prev = (at(k) - at(k - 1)).normalized(), u_next = (at(k + 1) - at(k)).normalized();
        const Vector3d pull_of_wire = T * (u_next - u_prev);  // force of the wire tension on the support
        const Vector3d t = track.frame(a.s_m).tangent();
        const Vector3d left = Vector3d::UnitZ().cross(t).normalized();
        const Vector3d to_mast = a.mast_left ? left : Vector3d(-left);
        // The arm supplies −(wire's pull) horizontally; + towards the mast = pull-off (thesis Fig. 16.21).
        const double expected = -pull_of_wire.dot(to_mast);
        EXPECT_NEAR(a.lateral_force_N, expected, 0.05 * std::abs(expected) + 2.0) << "support " << k;
        EXPECT_EQ(a.pull_off, expected > 0.0) << "support " << k << " at " << a.s_m << " m";
        // The reported angle is the arm's in the FE model: the bar from the wire node to its hinge.
        const fem::Bar* arm = nullptr;
        for (const fem::Bar& bar : m.fe.bars)
            if (bar.i == m.cw_support_nodes[k] && bar.geometric_stiffness) arm = &bar;
        ASSERT_NE(arm, nullptr) << "support " << k;
        const Vector3d along = m.fe.nodes[static_cast<std::size_t>(arm->j)].p0_W - m.fe.nodes[static_cast<std::size_t>(arm->i)].p0_W;
        EXPECT_NEAR(a.angle_deg, std::atan2(std::abs(along.z()), along.head<2>().norm()) * 180.0 / M_PI, 1e-6) << k;
        (a.pull_off ? pull : push)++;
    }
    // Zig-zag on straight track with the masts on one side alternates; in the 2000 m curve with
    // ±200 mm every arm pulls the wire outwards, towards the masts.
    EXPECT_GT(pull, 0);
    EXPECT_GT(push, 0);
    for (const models::SteadyArmInfo& a : m.steady_arms) {
        if (a.radius_m != 2000.0 || a.end) continue;
        EXPECT_TRUE(a.pull_off) << "arm at " << a.s_m << " m in the curve";
    }
}

// After the initialisation the statically loaded contact wire lies at its design position (Eq.
// 16.1–16.3) at every support and dropper within 0.5 mm, in a canted 4000 m curve and its
// transition: supports at r_t + A_t [0, b, h_cw], droppers on the chord between the supports with
// the pre-sag below.
TEST(CatenaryLayout, LoadedContactWireIsAtItsDesignPositionInCurves) {
    const Case& kase = curve_case();
    const CatenaryConfig& c = kase.catenary;
    const geometry::CurvedTrack track = geometry::CurvedTrack::from_segments(
        {{geometry::Segment::Kind::Straight, 220.0, 0.0, 0.0, 0.0},
         {geometry::Segment::Kind::Clothoid, 275.0, 1.0 / 4000.0, -geometry::cant_from_cross_level(0.16, 1.5), 0.0},
         {geometry::Segment::Kind::Arc, 715.0, 1.0 / 4000.0, -geometry::cant_from_cross_level(0.16, 1.5), 0.0}});
    const models::CatenaryModel m = models::build_catenary(c, track);
    const Static st = solve_static(m);
    std::vector<Vector3d> r_cw;
    for (std::size_t k = 0; k < m.support_s.size(); ++k)
        r_cw.push_back(track.frame(m.support_s[k]).to_world({0.0, m.steady_arms[k].stagger_m, c.contact_wire_height}));
    double worst_support = 0.0, worst_dropper = 0.0;
    for (std::size_t k = 0; k < m.cw_support_nodes.size(); ++k)
        worst_support = std::max(worst_support, (loaded_position(m, st, m.cw_support_nodes[k]) - r_cw[k]).norm());
    const std::size_t per_span = c.droppers.positions.size();
    for (std::size_t i = 0; i < m.cw_dropper_nodes.size(); ++i) {
        const std::size_t span = i / per_span, j = i % per_span;
        const Vector3d chord = r_cw[span + 1] - r_cw[span];
        const Vector3d design = r_cw[span] + c.droppers.positions[j] * chord / c.span_length -
                                c.droppers.presag[j] * Vector3d::UnitZ();
        worst_dropper = std::max(worst_dropper, (loaded_position(m, st, m.cw_dropper_nodes[i]) - design).norm());
    }
    std::printf("[ info ] 4000 m curve: loaded contact wire off its design position by at most %.4f mm at "
                "supports, %.4f mm at droppers\n", worst_support * 1e3, worst_dropper * 1e3);
    // The issue asks for 0.5 mm; the builder's own limit (docs/user-guide.md) is 0.1 mm.
    EXPECT_LT(worst_support, 0.1e-3);
    EXPECT_LT(worst_dropper, 0.1e-3);
    // The track's cant tilts the cantilever positions: the contact wire at a curve support is not
    // at h_cw above the centreline vertically but along the canted normal.
    const geometry::TrackFrame f = track.frame(m.support_s.back() - 100.0);
    EXPECT_GT(std::abs(f.normal().y()), 0.1);
}

// A radius tighter than every rule is a clear input error, naming the layout key.
TEST(CatenaryLayout, RadiusWithoutARuleIsAnInputError) {
    CatenaryConfig c = curve_case().catenary;
    c.layout.rules = {{0.0, 55.0, 0.2, -0.2}, {3000.0, 55.0, 0.2, 0.0}};  // nothing for R ≤ 3000 m
    c.layout.source = {"case.yaml", 12, "catenary.layout"};
    const geometry::CurvedTrack track = left_curve(1000.0);
    try {
        (void)models::build_catenary(c, track);
        FAIL() << "expected an InputError";
    } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("catenary.layout.rules"), std::string::npos) << what;
        EXPECT_NE(what.find("no layout rule covers the track radius"), std::string::npos) << what;
    }
}

// Sections and overlaps (catenary.sections): three sections of 8 spans with 3-span overlaps on
// the LN2 catenary. In each overlap (supports o0..o3) the outgoing wire stays at working height at
// o0 and o1, rises to rise/2 at o2 and to rise at its anchor o3, at +separation/2 (+anchor_offset
// at the anchor); the incoming wire mirrors it on the other side. Anchors carry no steady arm;
// both wires' supports are listed at the shared masts; each section is a contact wire of its own.
TEST(CatenaryLayout, SectionsOverlapGeometryAndAnchors) {
    CatenaryConfig c = io::load_case(std::string(RAILCOSIM_SOURCE_DIR) + "/examples/ln2-overlap/single-overlap.yaml").catenary;
    c.spans = 14;  // grid 0..18 with the 2 + 2 entry and exit spans: sections [0,8], [5,13], [10,18]
    c.sections.spans_per_section = 8;
    c.sections.overlap_spans = 3;
    const SectionsConfig& sc = c.sections;
    const geometry::StraightTrack track;
    const models::CatenaryModel m = models::build_catenary(c, track);
    ASSERT_EQ(m.contact_wires.size(), 3u);
    EXPECT_EQ(m.contact_wires[0].name, "section1");
    EXPECT_EQ(m.contact_wires[2].name, "section3");
    ASSERT_EQ(m.cw_support_nodes.size(), 27u);  // 9 supports in each of the 3 sections
    ASSERT_EQ(m.cw_support_s.size(), m.cw_support_nodes.size());
    const double L = c.span_length, h = c.contact_wire_height, s0 = -2 * L;  // grid 0 is at −2 spans
    // Design position of a section's contact wire at a support: p0 of its node (the contact wire's
    // mesh stays on the design chords).
    auto at = [&](int section, int grid) {
        for (std::size_t k = 0; k < m.cw_support_nodes.size(); ++k) {
            const int first = section * 5;  // sections start every spans_per_section − overlap_spans = 5 supports
            if (static_cast<int>(k) / 9 == section && static_cast<int>(k) % 9 == grid - first) {
                EXPECT_NEAR(m.cw_support_s[k], s0 + grid * L, 1e-9);
                return m.fe.nodes[static_cast<std::size_t>(m.cw_support_nodes[k])].p0_W;
            }
        }
        ADD_FAILURE() << "no support " << grid << " in section " << section;
        return Vector3d(Vector3d::Zero());
    };
    const double sep = sc.separation, rise = sc.rise, off = sc.anchor_offset;
    for (int o = 0; o < 2; ++o) {  // the overlaps at grid 5..8 (sections 1–2) and 10..13 (sections 2–3)
        const int g0 = 5 + 5 * o;
        SCOPED_TRACE("overlap at grid " + std::to_string(g0));
        // Outgoing (section o): o1 and o2 at +sep/2, the anchor o3 further out; heights 0, 0, rise/2, rise.
        EXPECT_NEAR(at(o, g0 + 1).y(), 0.5 * sep, 1e-12);
        EXPECT_NEAR(at(o, g0 + 2).y(), 0.5 * sep, 1e-12);
        EXPECT_NEAR(at(o, g0 + 3).y(), 0.5 * sep + off, 1e-12);
        EXPECT_NEAR(at(o, g0 + 0).z() - h, 0.0, 1e-12);
        EXPECT_NEAR(at(o, g0 + 1).z() - h, 0.0, 1e-12);
        EXPECT_NEAR(at(o, g0 + 2).z() - h, 0.5 * rise, 1e-12);
        EXPECT_NEAR(at(o, g0 + 3).z() - h, rise, 1e-12);
        // Incoming (section o + 1): the anchor o0 out and up, then −sep/2 at o1, o2; heights rise, rise/2, 0, 0.
        EXPECT_NEAR(at(o + 1, g0 + 0).y(), -0.5 * sep - off, 1e-12);
        EXPECT_NEAR(at(o + 1, g0 + 1).y(), -0.5 * sep, 1e-12);
        EXPECT_NEAR(at(o + 1, g0 + 2).y(), -0.5 * sep, 1e-12);
        EXPECT_NEAR(at(o + 1, g0 + 0).z() - h, rise, 1e-12);
        EXPECT_NEAR(at(o + 1, g0 + 1).z() - h, 0.5 * rise, 1e-12);
        EXPECT_NEAR(at(o + 1, g0 + 2).z() - h, 0.0, 1e-12);
        EXPECT_NEAR(at(o + 1, g0 + 3).z() - h, 0.0, 1e-12);
    }
    // Steady arms: every support but the 4 anchors (the line ends are absorbing, with arms).
    EXPECT_EQ(m.steady_arms.size(), 27u - 4u);
    for (const models::SteadyArmInfo& a : m.steady_arms) {
        for (double anchor_s : {s0 + 5 * L, s0 + 8 * L, s0 + 10 * L, s0 + 13 * L}) {
            const bool anchor_of_this_section = std::abs(a.s_m - anchor_s) < 1e-9 &&
                                                ((a.section == 0 && anchor_s == s0 + 8 * L) ||
                                                 (a.section == 1 && (anchor_s == s0 + 5 * L || anchor_s == s0 + 13 * L)) ||
                                                 (a.section == 2 && anchor_s == s0 + 10 * L));
            EXPECT_FALSE(anchor_of_this_section) << "an anchor has no steady arm: section " << a.section << " at " << a.s_m;
        }
    }
    EXPECT_LT(m.init.max_deviation_supports_m, 0.1e-3);
    EXPECT_LT(m.init.max_deviation_droppers_m, 0.1e-3);
}

// Sections that could not hold their overlaps are refused, naming the key.
TEST(CatenaryLayout, SectionsTooShortForTheirOverlapsAreAnInputError) {
    CatenaryConfig c = io::load_case(std::string(RAILCOSIM_SOURCE_DIR) + "/examples/ln2-overlap/single-overlap.yaml").catenary;
    c.spans = 14;
    c.sections.spans_per_section = 5;  // < 2 × 3
    const geometry::StraightTrack track;
    try {
        (void)models::build_catenary(c, track);
        FAIL() << "expected an InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("spans_per_section"), std::string::npos) << e.what();
    }
}
