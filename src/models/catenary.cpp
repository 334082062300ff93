#include "models/catenary.hpp"

#include <chrono>
#include <cmath>
#include <fmt/format.h>

#include "core/error.hpp"
#include "fem/nonlinear.hpp"
#include "fem/solver.hpp"

namespace railcosim::models {
namespace {

// Damping groups of the catenary model (index into FeModel::damping_groups).
enum Group : int { kGlobal = 0, kContactWire = 1, kMessengerWire = 2, kDroppers = 3, kSteadyArms = 4 };

struct AttachPoint {
    double s;             // track position
    Eigen::Vector3d p_W;  // design position of the wire there
    int support = -1;     // support index, or −1 for a dropper
    int dropper = -1;     // global dropper index, or −1 for a support
};

struct WireMesh {
    std::vector<int> attach_nodes;  // node at each attachment point
    std::vector<int> nodes;         // all nodes, in order
    std::vector<int> beams;         // all beams, in order
};

fem::BeamSection wire_section(const WireConfig& w) {
    fem::BeamSection s;
    s.EA = w.axial_stiffness;
    s.EIy = s.EIz = w.bending_stiffness;
    // Torsion is not part of the layout data; GJ = EI keeps the torsional DOF well posed and
    // does not couple into the vertical response of a straight wire [assumption].
    s.GJ = w.bending_stiffness;
    s.mass_per_length = w.mass_per_length;
    s.polar_inertia_per_length = w.mass_per_length * w.area / (2.0 * M_PI);  // ρA·r²/2, r² = A/π
    return s;
}

// Cuts a wire at its attachment points and meshes each interval into n beams on the chord.
WireMesh mesh_wire(fem::FeModel& fe, const std::vector<AttachPoint>& pts, int n, const WireConfig& w, int group,
                   const Eigen::Vector3d& up_W) {
    WireMesh m;
    const fem::BeamSection sec = wire_section(w);
    for (std::size_t k = 0; k < pts.size(); ++k) {
        if (k == 0) {
            m.attach_nodes.push_back(fe.add_node(pts[0].p_W));
            m.nodes.push_back(m.attach_nodes.back());
            continue;
        }
        const Eigen::Vector3d& a = pts[k - 1].p_W;
        const Eigen::Vector3d& b = pts[k].p_W;
        for (int e = 1; e <= n; ++e) {
            const int prev = m.nodes.back();
            const int node = fe.add_node(a + (b - a) * (static_cast<double>(e) / n));
            m.nodes.push_back(node);
            fem::Beam beam;
            beam.i = prev;
            beam.j = node;
            beam.section = sec;
            beam.tension_N = w.tension;
            beam.v_ref_W = up_W;
            beam.damping_group = group;
            fe.beams.push_back(beam);
            m.beams.push_back(static_cast<int>(fe.beams.size()) - 1);
        }
        m.attach_nodes.push_back(m.nodes.back());
    }
    return m;
}

// Vertical sag of the messenger below its support chord, from the equilibrium of a taut string
// with horizontal tension T under its weight and the dropper loads: sag(x) = M(x) / T, M the
// simply supported bending moment (Irvine, Cable Structures, §1). Only the starting guess of the
// initialisation; the mesh update makes it exact for the FE model.
std::vector<double> messenger_sag_guess(const CatenaryConfig& c, double g) {
    const auto& a = c.droppers.positions;
    const std::size_t n = a.size();
    const double L = c.span_length;
    std::vector<double> load(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double left = i == 0 ? 0.0 : a[i - 1];
        const double right = i + 1 == n ? L : a[i + 1];
        const double trib = 0.5 * (right - left);
        load[i] = g * (c.contact_wire.mass_per_length * trib + c.contact_wire.claw_mass +
                       c.messenger_wire.claw_mass + c.droppers.mass_per_length * c.encumbrance);
    }
    std::vector<double> sag(n);
    const double w = g * c.messenger_wire.mass_per_length;
    for (std::size_t i = 0; i < n; ++i) {
        const double x = a[i];
        double M = 0.5 * w * x * (L - x);
        for (std::size_t j = 0; j < n; ++j) M += load[j] * (x < a[j] ? x * (L - a[j]) / L : a[j] * (L - x) / L);
        sag[i] = M / c.messenger_wire.tension;
    }
    return sag;
}

double stagger_at_support(const CatenaryConfig& c, int k) {
    const auto m = static_cast<int>(c.stagger.size());
    return c.stagger[static_cast<std::size_t>(((k % m) + m) % m)];
}

const RayleighConfig& group_damping(const DampingConfig& d, const std::optional<RayleighConfig>& o) {
    return o ? *o : d.global;
}

// Everything of the layout that does not change during the initialisation.
struct Layout {
    int total_spans = 0;
    std::vector<double> support_s;    // track position of each support; 0 = start of the first modelled span
    std::vector<AttachPoint> cw, mw;  // attachment points of each wire
    std::vector<double> dropper_s;
};

Layout make_layout(const CatenaryConfig& c, const geometry::TrackGeometry& track, double g) {
    Layout lay;
    lay.total_spans = c.ends.entry_spans + c.spans + c.ends.exit_spans;
    const double L = c.span_length;
    const std::vector<double> sag = messenger_sag_guess(c, g);
    int dropper = 0;
    for (int k = 0; k <= lay.total_spans; ++k) {
        const double s0 = (k - c.ends.entry_spans) * L;  // entry spans at negative positions
        lay.support_s.push_back(s0);
        const double b0 = stagger_at_support(c, k);
        const geometry::TrackFrame f0 = track.frame(s0);
        // Eq. 5.1–5.2: r_cw = r_t + A_t [0, ±b, h_cw],  r_mw = r_cw + A_t [0, 0, h_e].
        lay.cw.push_back({s0, f0.to_world({0.0, b0, c.contact_wire_height}), k, -1});
        lay.mw.push_back({s0, f0.to_world({0.0, b0, c.contact_wire_height + c.encumbrance}), k, -1});
        if (k == lay.total_spans) break;
        const double b1 = stagger_at_support(c, k + 1);
        for (std::size_t i = 0; i < c.droppers.positions.size(); ++i, ++dropper) {
            const double x = c.droppers.positions[i];
            const double s = s0 + x;
            const double b = b0 + (b1 - b0) * x / L;  // straight in plan between supports
            const double presag = c.droppers.presag.empty() ? 0.0 : c.droppers.presag[i];
            const geometry::TrackFrame f = track.frame(s);
            lay.cw.push_back({s, f.to_world({0.0, b, c.contact_wire_height - presag}), -1, dropper});
            lay.mw.push_back({s, f.to_world({0.0, b, c.contact_wire_height + c.encumbrance - sag[i]}), -1, dropper});
            lay.dropper_s.push_back(s);
        }
    }
    return lay;
}

// The FE model for a given messenger mesh. `initialising`: supports pinned (step 1); otherwise
// steady arms and messenger supports pre-stressed with the reactions (step 3).
struct Built {
    fem::FeModel fe;
    WireMesh cw, mw;
    std::vector<int> dropper_bars;
    std::vector<int> cw_support_nodes, mw_support_nodes;
};

Built build_mesh(const CatenaryConfig& c, const Layout& lay, const std::vector<Eigen::Vector3d>& mw_nodes_W,
                 const std::vector<double>& dropper_tension, const geometry::TrackGeometry& track) {
    Built b;
    fem::FeModel& fe = b.fe;
    const DampingConfig& d = c.damping;
    auto rayleigh = [](const RayleighConfig& r) { return fem::Rayleigh{r.alpha, r.beta}; };
    fe.damping_groups = {rayleigh(d.global), rayleigh(group_damping(d, d.contact_wire)),
                         rayleigh(group_damping(d, d.messenger_wire)), rayleigh(group_damping(d, d.droppers)),
                         rayleigh(group_damping(d, d.steady_arms))};
    fe.damping_group_names = {"global", "contact_wire", "messenger_wire", "droppers", "steady_arms"};
    const Eigen::Vector3d up_W = track.frame(0.0).normal();
    const int n = c.mesh.elements_between_droppers;
    b.cw = mesh_wire(fe, lay.cw, n, c.contact_wire, kContactWire, up_W);
    b.mw = mesh_wire(fe, lay.mw, n, c.messenger_wire, kMessengerWire, up_W);
    if (!mw_nodes_W.empty()) {
        RAILCOSIM_CHECK(mw_nodes_W.size() == b.mw.nodes.size(), "messenger mesh size");
        for (std::size_t k = 0; k < b.mw.nodes.size(); ++k) fe.nodes[static_cast<std::size_t>(b.mw.nodes[k])].p0_W = mw_nodes_W[k];
    }
    for (std::size_t k = 0; k < lay.cw.size(); ++k) {
        const int cw_node = b.cw.attach_nodes[k], mw_node = b.mw.attach_nodes[k];
        if (lay.cw[k].support >= 0) {
            b.cw_support_nodes.push_back(cw_node);
            b.mw_support_nodes.push_back(mw_node);
            if (c.steady_arm.registration_mass > 0.0) fe.masses.push_back({cw_node, c.steady_arm.registration_mass});
            if (c.messenger_support.mass > 0.0) fe.masses.push_back({mw_node, c.messenger_support.mass});
            continue;
        }
        const int di = lay.cw[k].dropper;
        fem::Bar bar;
        bar.i = cw_node;  // bottom
        bar.j = mw_node;  // top
        const double len = (fe.nodes[static_cast<std::size_t>(mw_node)].p0_W - fe.nodes[static_cast<std::size_t>(cw_node)].p0_W).norm();
        bar.k_axial_N_per_m = c.droppers.stiffness > 0.0 ? c.droppers.stiffness : c.droppers.axial_stiffness / len;
        bar.tension_N = dropper_tension.empty() ? 0.0 : dropper_tension[static_cast<std::size_t>(di)];
        bar.mass_kg = c.droppers.mass_per_length * len;
        bar.tension_only = true;
        bar.compression_stiffness_ratio = c.droppers.compression_stiffness_ratio;
        bar.damping_group = kDroppers;
        fe.bars.push_back(bar);
        b.dropper_bars.push_back(static_cast<int>(fe.bars.size()) - 1);
        if (c.contact_wire.claw_mass > 0.0) fe.masses.push_back({cw_node, c.contact_wire.claw_mass});
        if (c.messenger_wire.claw_mass > 0.0) fe.masses.push_back({mw_node, c.messenger_wire.claw_mass});
    }
    return b;
}

void pin_supports(Built& b) {
    for (int node : b.cw_support_nodes) b.fe.constraints.push_back(fem::Constraint::pinned(node));
    for (int node : b.mw_support_nodes) b.fe.constraints.push_back(fem::Constraint::pinned(node));
}

// Step 3: replace the support pins by pre-stressed steady arms / messenger supports, and apply
// the end conditions.
void add_supports(const CatenaryConfig& c, Built& b, const std::vector<Eigen::Vector3d>& cw_reaction,
                  const std::vector<Eigen::Vector3d>& mw_reaction, const std::vector<Eigen::Vector3d>& tangent_W) {
    fem::FeModel& fe = b.fe;
    const std::size_t ns = b.cw_support_nodes.size();
    const bool absorbing = c.ends.termination == "absorbing";
    for (std::size_t k = 0; k < ns; ++k) {
        const bool end = k == 0 || k + 1 == ns;
        const int cw = b.cw_support_nodes[k], mw = b.mw_support_nodes[k];
        if (end && !absorbing) {  // pinned wire ends: the reaction stays in the pin
            fe.constraints.push_back(fem::Constraint::pinned(cw));
            fe.constraints.push_back(fem::Constraint::pinned(mw));
            continue;
        }
        // The reaction along the track (at the wire ends: the whole wire tension, anchored by the
        // termination) is not the steady arm's; it stays in an along-track pin at the ends and is
        // kept as a constant force elsewhere (where it is ~0 on regular spans).
        const Eigen::Vector3d& t = tangent_W[k];
        const Eigen::Vector3d along = cw_reaction[k].dot(t) * t;
        // Steady arm, pull-off: a hinged bar along the force it must supply, T e = R⊥ − (m/2)·g
        // (the consistent bar load puts half the arm's weight on the wire end).
        const Eigen::Vector3d need = cw_reaction[k] - along - 0.5 * c.steady_arm.mass * fe.gravity_W;
        const double T = need.norm();
        if (T < 1e-6)
            throw NumericalError(fmt::format("steady arm at support {} carries no force, so it would not hold the contact "
                                             "wire; give the contact wire a stagger or a pre-sag", k));
        const Eigen::Vector3d e = need / T;
        const int hinge = fe.add_node(fe.nodes[static_cast<std::size_t>(cw)].p0_W + c.steady_arm.length * e);
        fe.constraints.push_back(fem::Constraint::pinned(hinge));
        fem::Bar arm;
        arm.i = cw;
        arm.j = hinge;
        arm.k_axial_N_per_m = c.steady_arm.axial_stiffness / c.steady_arm.length;
        arm.tension_N = T;
        arm.geometric_stiffness = true;  // the pendulum stiffness T/L of the hinged arm
        arm.mass_kg = c.steady_arm.mass;
        arm.damping_group = kSteadyArms;
        fe.bars.push_back(arm);
        if (!end && along.norm() > 0.0) {
            fem::SpringDamper hold;
            hold.i = cw;
            for (int i = 0; i < 3; ++i) hold.preload[static_cast<std::size_t>(i)] = along[i];
            fe.springs.push_back(hold);
        }
        // Messenger support: pinned along and across the track, vertical spring pre-loaded with the
        // vertical reaction (0 stiffness: pinned).
        if (c.messenger_support.vertical_stiffness > 0.0) {
            fe.constraints.push_back({mw, {true, true, false, false, false, false}});
            fem::SpringDamper s;
            s.i = mw;
            s.stiffness[2] = c.messenger_support.vertical_stiffness;
            s.damping[2] = c.messenger_support.vertical_damping;
            s.preload[2] = mw_reaction[k][2];
            fe.springs.push_back(s);
        } else {
            fe.constraints.push_back(fem::Constraint::pinned(mw));
        }
        if (end) {
            // Absorbing termination: the wire continues beyond the model as a semi-infinite taut string,
            // whose transverse impedance is a dashpot c = sqrt(T ρ) (world y and z: transverse for a
            // track along x; on other headings the y dashpot also damps a little along the track).
            for (auto [node, wire] : {std::pair{cw, &c.contact_wire}, std::pair{mw, &c.messenger_wire}}) {
                fem::SpringDamper dash;
                dash.i = node;
                dash.damping[1] = dash.damping[2] = std::sqrt(wire->tension * wire->mass_per_length);
                fe.springs.push_back(dash);
            }
            // The contact wire's tension is anchored along the track by a bar pre-stressed with it,
            // axially as stiff as one span of wire and without geometric stiffness, so it holds the
            // end along the track only (the messenger end is held by its support's pins).
            const double T_end = along.norm();
            if (T_end > 0.0) {
                const Eigen::Vector3d e_out = along / T_end;
                const int anchor = fe.add_node(fe.nodes[static_cast<std::size_t>(cw)].p0_W + e_out);
                fe.constraints.push_back(fem::Constraint::pinned(anchor));
                fem::Bar tie;
                tie.i = cw;
                tie.j = anchor;
                tie.k_axial_N_per_m = c.contact_wire.axial_stiffness / c.span_length;
                tie.tension_N = T_end;
                tie.geometric_stiffness = false;
                fe.bars.push_back(tie);
            }
        }
    }
}

}  // namespace

double wave_speed(const WireConfig& w) { return std::sqrt(w.tension / w.mass_per_length); }

CatenaryModel build_catenary(const CatenaryConfig& c, const geometry::TrackGeometry& track) {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    const double g = 9.80665;
    const Layout lay = make_layout(c, track, g);
    const std::size_t ndrop = lay.dropper_s.size();
    if (ndrop == 0) throw InputError(c.droppers.source.file, c.droppers.source.line, "catenary.droppers.positions",
                                     "a catenary needs at least one dropper per span");

    std::vector<Eigen::Vector3d> mw_nodes;
    std::vector<double> tension(ndrop, 0.0);
    Eigen::VectorXd u;
    CatenaryModel out;
    Built b;
    fem::FeSystem sys;
    const auto nd = static_cast<Eigen::Index>(ndrop);
    Eigen::VectorXd T0 = Eigen::VectorXd::Zero(nd);
    Eigen::PartialPivLU<Eigen::MatrixXd> J_lu;  // Jacobian of the first geometry, reused (chord method)
    // Load of the dropper pre-stress T: Σ T_i h_i with h_i = −g_i (assembly convention, model.hpp).
    auto prestress_load = [&](const Built& bm, const fem::FeSystem& sy, const Eigen::VectorXd& T, Eigen::Index col,
                              Eigen::MatrixXd* H) {
        Eigen::VectorXd f = Eigen::VectorXd::Zero(sy.n);
        for (std::size_t i = 0; i < ndrop; ++i) {
            const fem::Bar& bar = bm.fe.bars[static_cast<std::size_t>(bm.dropper_bars[i])];
            const auto dofs = fem::bar_free_dofs(sy, bar);
            const auto gvec = fem::bar_direction_vector(bm.fe.nodes[static_cast<std::size_t>(bar.i)].p0_W,
                                                        bm.fe.nodes[static_cast<std::size_t>(bar.j)].p0_W);
            for (int k = 0; k < 6; ++k) {
                const int a = dofs[static_cast<std::size_t>(k)];
                if (a < 0) continue;
                if (H) (*H)(a, col + static_cast<Eigen::Index>(i)) -= gvec[k];
                else f[a] -= gvec[k] * T[static_cast<Eigen::Index>(i)];
            }
        }
        return f;
    };
    // r_i = ζ·u of the contact wire at dropper i (0 when the wire is at its design height).
    auto residual = [&](const Built& bm, const fem::FeSystem& sy, const Eigen::MatrixXd& U, Eigen::Index col) {
        Eigen::VectorXd r(nd);
        for (std::size_t i = 0; i < ndrop; ++i) {
            const int node = bm.fe.bars[static_cast<std::size_t>(bm.dropper_bars[i])].i;
            const Eigen::Vector3d zeta = track.frame(lay.dropper_s[i]).normal();
            double v = 0.0;
            for (int k = 0; k < 3; ++k) {
                const int a = sy.free_dof(node, k);
                if (a >= 0) v += zeta[k] * U(a, col);
            }
            r[static_cast<Eigen::Index>(i)] = v;
        }
        return r;
    };
    for (int iter = 1;; ++iter) {
        b = build_mesh(c, lay, mw_nodes, {}, track);
        pin_supports(b);
        sys = fem::assemble(b.fe);
        const fem::FactorisedSpd K(sys.K);
        if (iter == 1) {
            // Exact Jacobian J_ij = ∂r_i/∂T0_j = ζ·(K⁻¹ h_j) at node i: one multi-right-hand-side solve.
            Eigen::MatrixXd H = Eigen::MatrixXd::Zero(sys.n, nd);
            prestress_load(b, sys, T0, 0, &H);
            const Eigen::MatrixXd W = K.solve(H);
            Eigen::MatrixXd J(nd, nd);
            for (Eigen::Index j = 0; j < nd; ++j) J.col(j) = residual(b, sys, W, j);
            J_lu.compute(J);
        }
        // Newton (chord) iterations on T0 for this geometry: the response is linear in T0, so with
        // the exact Jacobian one step is exact; later geometries reuse it and need two or three.
        K.solve(sys.f_const + prestress_load(b, sys, T0, 0, nullptr), u);
        for (int inner = 0;; ++inner) {
            const Eigen::VectorXd r = residual(b, sys, u, 0);
            if (r.lpNorm<Eigen::Infinity>() < 1e-10) break;
            if (inner >= 20) throw NumericalError("catenary initialisation: the dropper pre-stress iteration does not converge");
            const Eigen::VectorXd dT = J_lu.solve(-r);
            if (!dT.allFinite()) throw NumericalError("catenary initialisation: singular dropper system");
            T0 += dT;
            Eigen::VectorXd du;
            K.solve(prestress_load(b, sys, dT, 0, nullptr), du);
            u += du;
        }
        for (std::size_t i = 0; i < ndrop; ++i) tension[i] = T0[static_cast<Eigen::Index>(i)];
        // Mesh update of the messenger (step 2).
        double move = 0.0;
        if (mw_nodes.empty()) {
            for (int node : b.mw.nodes) mw_nodes.push_back(b.fe.nodes[static_cast<std::size_t>(node)].p0_W);
        }
        for (std::size_t k = 0; k < b.mw.nodes.size(); ++k) {
            const Eigen::Vector3d du = fem::node_translation(sys, u, b.mw.nodes[k]);
            move = std::max(move, du.norm());
            mw_nodes[k] += du;
        }
        out.init.geometry_iterations = iter;
        if (move < 1e-5) break;
        if (iter >= 20)
            throw NumericalError(fmt::format("catenary initialisation: the messenger still moves {:.3g} mm after {} "
                                             "mesh updates", move * 1e3, iter));
    }
    // Support reactions on the last solved geometry.
    std::vector<Eigen::Vector3d> cw_reac, mw_reac;
    for (int node : b.cw_support_nodes) cw_reac.push_back(fem::support_reaction(sys, u, node));
    for (int node : b.mw_support_nodes) mw_reac.push_back(fem::support_reaction(sys, u, node));
    // The dropper tension in the loaded state is T0 + k g·u; rebuild the final model with the
    // pre-stress T0 on the updated messenger geometry.
    Built fin = build_mesh(c, lay, mw_nodes, tension, track);
    std::vector<Eigen::Vector3d> tangents;
    for (double s : lay.support_s) tangents.push_back(track.frame(s).tangent());
    add_supports(c, fin, cw_reac, mw_reac, tangents);
    const fem::FeSystem fsys = fem::assemble(fin.fe);
    const fem::FactorisedSpd Kf(fsys.K);
    const fem::StaticResult st = fem::solve_static(fin.fe, fsys, Kf, Eigen::VectorXd::Zero(fsys.n));
    const fem::SlackBars slack(fin.fe, fsys);
    out.init.min_dropper_tension_N = 1e300;
    out.init.max_dropper_tension_N = -1e300;
    for (std::size_t k = 0; k < slack.size(); ++k) {
        const double N = slack.force(k, st.d);
        out.init.min_dropper_tension_N = std::min(out.init.min_dropper_tension_N, N);
        out.init.max_dropper_tension_N = std::max(out.init.max_dropper_tension_N, N);
    }
    if (out.init.min_dropper_tension_N <= 0.0)
        throw NumericalError(fmt::format("catenary initialisation: a dropper is in compression ({:.1f} N) at the design "
                                         "geometry; the pre-sag or the dropper layout cannot be held by the droppers",
                                         out.init.min_dropper_tension_N));
    for (std::size_t i = 0; i < ndrop; ++i) {
        const int node = fin.fe.bars[static_cast<std::size_t>(fin.dropper_bars[i])].i;
        const double dev = track.frame(lay.dropper_s[i]).normal().dot(fem::node_translation(fsys, st.d, node));
        out.init.max_deviation_droppers_m = std::max(out.init.max_deviation_droppers_m, std::abs(dev));
    }
    for (std::size_t k = 0; k < fin.cw_support_nodes.size(); ++k) {
        const double dev = track.frame(lay.support_s[k]).normal().dot(
            fem::node_translation(fsys, st.d, fin.cw_support_nodes[k]));
        out.init.max_deviation_supports_m = std::max(out.init.max_deviation_supports_m, std::abs(dev));
    }

    out.fe = std::move(fin.fe);
    out.contact_wires = {{"contact_wire", fin.cw.beams, contact_wire_radius(c)}};
    out.cw_support_nodes = fin.cw_support_nodes;
    out.support_s = lay.support_s;
    out.dropper_bars = fin.dropper_bars;
    out.dropper_s = lay.dropper_s;
    for (int bar : fin.dropper_bars) out.cw_dropper_nodes.push_back(out.fe.bars[static_cast<std::size_t>(bar)].i);
    out.span_length = c.span_length;
    out.first_span_start_s = 0.0;
    out.last_span_end_s = c.spans * c.span_length;
    out.counts.spans = lay.total_spans;
    out.counts.droppers = static_cast<int>(ndrop);
    out.counts.nodes = static_cast<int>(out.fe.nodes.size());
    out.counts.beams = static_cast<int>(out.fe.beams.size());
    out.counts.bars = static_cast<int>(out.fe.bars.size());
    out.counts.springs = static_cast<int>(out.fe.springs.size());
    out.counts.dofs = fsys.n;
    out.init.seconds = std::chrono::duration<double>(clock::now() - t0).count();
    return out;
}

double contact_wire_radius(const CatenaryConfig& c) { return std::sqrt(c.contact_wire.area / M_PI); }

}  // namespace railcosim::models
