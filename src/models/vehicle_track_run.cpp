// A railway vehicle on a track through the time loop (models/vehicle_track_run.hpp).
#include "models/vehicle_track_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>

#include "core/error.hpp"
#include "models/rail_point.hpp"
#include "models/vehicle_side.hpp"
#include "models/wheel_rail_coupling.hpp"
#include "sim/run_control.hpp"

namespace railcosim::models {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

double thread_cpu_s() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

Vector3d free_translation(const fem::FeSystem& sys, const VectorXd& x, int node) {
    Vector3d u = Vector3d::Zero();
    if (node < 0 || x.size() == 0) return u;
    for (int k = 0; k < 3; ++k) {
        const int a = sys.free_dof(node, k);
        if (a >= 0) u[k] = x[a];
    }
    return u;
}

// The force of a spring-damper's translations on its node j (world): K_W Δu + C_W Δv, Δ = node i −
// node j (j: the lower node, or the ground). The vertical load it carries downward from i to j is
// −e_z · (this force): a rail moving down onto its sleeper pushes the sleeper down.
Vector3d element_force(const fem::SpringDamper& sp, const fem::FeSystem& sys, const VectorXd& du, const VectorXd& v) {
    const Matrix3d& R = sp.R_WS;
    const Vector3d k(sp.stiffness[0], sp.stiffness[1], sp.stiffness[2]), c(sp.damping[0], sp.damping[1], sp.damping[2]);
    const Vector3d dd = free_translation(sys, du, sp.i) - free_translation(sys, du, sp.j);
    const Vector3d dv = free_translation(sys, v, sp.i) - free_translation(sys, v, sp.j);
    return R * (k.asDiagonal() * (R.transpose() * dd)) + R * (c.asDiagonal() * (R.transpose() * dv));
}
double carried_load(const fem::SpringDamper& sp, const fem::FeSystem& sys, const VectorXd& du, const VectorXd& v) {
    return -element_force(sp, sys, du, v).z();
}

// The wheelset contact of the coupling as the rigid-track model's record type.
void as_contact(const WheelsetRailState& w, WheelsetContact& c) {
    c.on_track = w.on_track;
    c.search_left = w.left.search;
    c.search_right = w.right.search;
    c.left = w.left.forces;
    c.right = w.right.forces;
}

// The sleeper nearest to arc position s (the sleepers are in order along the track).
std::size_t nearest_sleeper(const TrackFeModel& m, double s) {
    const auto it = std::lower_bound(m.sleepers.begin(), m.sleepers.end(), s,
                                     [](const SleeperMesh& a, double x) { return a.s_m < x; });
    std::size_t k = static_cast<std::size_t>(it - m.sleepers.begin());
    if (k == m.sleepers.size() || (k > 0 && s - m.sleepers[k - 1].s_m < m.sleepers[k].s_m - s)) --k;
    return k;
}

class Records final : public sim::Recorder {
public:
    Records(const VehicleModel& vehicle, const TrackFeModel& model, const TrackSubsystem& fe, const RailPoints& pts,
            const WheelRailCoupling& coupling, VehicleSubsystem& side, const std::vector<WheelsetRailState>& start,
            const VectorXd& d_gravity, const VehicleTrackOptions& o, const VehicleRunOptions& ro, VehicleTrackResult& out)
        : vehicle_(vehicle), model_(model), fe_(fe), pts_(pts), coupling_(coupling), side_(side), start_(start), o_(o),
          out_(out), rec_(vehicle, ro, out.records), contacts_(vehicle.wheelsets.size()) {
        gravity_.d = d_gravity;
        gravity_.v = VectorXd::Zero(d_gravity.size());
        out_.under_wheels.resize(vehicle.wheelsets.size());
        for (double s : o.sections_m) {
            TrackSectionRecord r;
            r.s_m = s;
            r.sleeper_s_m = model.sleepers[nearest_sleeper(model, s)].s_m;
            out_.sections.push_back(r);
        }
    }
    void record(long step, double t) override {
        if (step % o_.record_every != 0) return;
        const std::vector<WheelsetRailState>& c = step == 0 ? start_ : coupling_.last();
        const fem::FeState& st = fe_.state();
        double pads = 0.0, ballast = 0.0;
        track_support_forces(model_, fe_.system(), st, gravity_.d, pads, ballast);
        record_all(c, st, pads, ballast);
        if (step == 0) return;
        out_.t_s.push_back(t);
        for (std::size_t k = 0; k < c.size(); ++k) {
            VehicleTrackWheelsetRecord& r = out_.wheelsets[k];
            r.s_m.push_back(c[k].on_track.s_m);
            r.y_m.push_back(c[k].on_track.pose.y_m);
            r.z_m.push_back(c[k].on_track.pose.z_m);
            r.yaw_rad.push_back(c[k].on_track.pose.yaw_rad);
            wheel(c[k].left, r.left);
            wheel(c[k].right, r.right);
        }
        out_.pad_force_N.push_back(pads);
        out_.ballast_force_N.push_back(ballast);
        if (o_.progress) o_.progress(t, o_.duration_s);
        if (o_.on_block && out_.records.t_s.size() >= std::max<std::size_t>(o_.block_outputs, 2)) hand_over();
    }
    void finish() { rec_.finish(); }
    // After finish(): the last block (VehicleTrackOptions::on_block; its CPU time is the writer's, not the run's).
    void last_block() {
        if (o_.on_block) hand_over();
    }

private:
    // VehicleTrackOptions::on_block: the records so far to the sink, then cleared (capacity kept).
    void hand_over() {
        rec_.hand_over([this](VehicleRunResult&) { o_.on_block(out_); });
        for (auto* v : {&out_.pads_sum_N, &out_.ballast_sum_N, &out_.t_s, &out_.pad_force_N, &out_.ballast_force_N}) v->clear();
        for (auto& w : out_.under_wheels)
            for (TrackUnderWheelRecord& u : w)
                for (auto* v : {&u.rail_deflection_m, &u.pad_force_N, &u.ballast_force_N}) v->clear();
        for (TrackSectionRecord& sec : out_.sections)
            for (TrackSectionRecord::Side& x : sec.side)
                for (auto* v : {&x.rail_vertical_m, &x.rail_lateral_m, &x.sleeper_vertical_m, &x.ballast_vertical_m, &x.pad_force_N,
                                &x.pad_lateral_force_N, &x.ballast_force_N})
                    v->clear();
        for (VehicleTrackWheelsetRecord& w : out_.wheelsets) {
            for (auto* v : {&w.s_m, &w.y_m, &w.z_m, &w.yaw_rad}) v->clear();
            for (VehicleTrackWheelRecord* r : {&w.left, &w.right})
                for (auto* v : {&r->Q_N, &r->Y_N, &r->rail_deflection_m}) v->clear();
        }
    }

    // The vehicle's records and the track's (sections, under the wheels) at the committed state.
    void record_all(const std::vector<WheelsetRailState>& c, const fem::FeState& st, double pads, double ballast) {
        for (std::size_t k = 0; k < c.size(); ++k) as_contact(c[k], contacts_[k]);
        const std::string why = rec_.record(side_.state(), contacts_);
        if (!why.empty()) side_.request_stop(why);
        out_.pads_sum_N.push_back(pads);
        out_.ballast_sum_N.push_back(ballast);
        for (std::size_t k = 0; k < c.size(); ++k)
            for (int side = 0; side < 2; ++side) {
                const WheelRailState& w = side == 0 ? c[k].left : c[k].right;
                TrackUnderWheelRecord& r = out_.under_wheels[k][static_cast<std::size_t>(side)];
                const Vector3d zeta = c[k].on_track.frame.R_WT.col(2);
                r.rail_deflection_m.push_back(-zeta.dot(pts_.motion(w.rail, st).u_W - pts_.motion(w.rail, gravity_).u_W));
                const SleeperMesh& sl = model_.sleepers[nearest_sleeper(model_, c[k].on_track.s_m)];
                r.pad_force_N.push_back(vertical_load(sl.pad[side], st));
                r.ballast_force_N.push_back(ballast_load(sl, side, st));
            }
        for (TrackSectionRecord& sec : out_.sections) {
            const geometry::TrackFrame f = vehicle_.track->frame(sec.s_m);
            const SleeperMesh& sl = model_.sleepers[nearest_sleeper(model_, sec.s_m)];
            for (int side = 0; side < 2; ++side) {
                TrackSectionRecord::Side& r = sec.side[static_cast<std::size_t>(side)];
                const RailPoint p = pts_.locate(side == 0 ? geometry::RailSide::Left : geometry::RailSide::Right, sec.s_m);
                const Vector3d u = pts_.motion(p, st).u_W - pts_.motion(p, gravity_).u_W;
                r.rail_vertical_m.push_back(f.R_WT.col(2).dot(u));
                r.rail_lateral_m.push_back(f.R_WT.col(1).dot(u));
                r.sleeper_vertical_m.push_back(f.R_WT.col(2).dot(node_change(sl.node[side], st)));
                if (sl.ballast_node[side] >= 0) r.ballast_vertical_m.push_back(f.R_WT.col(2).dot(node_change(sl.ballast_node[side], st)));
                r.pad_force_N.push_back(vertical_load(sl.pad[side], st));
                r.ballast_force_N.push_back(ballast_load(sl, side, st));
                const fem::SpringDamper& pad = model_.fe.springs[static_cast<std::size_t>(sl.pad[side])];
                r.pad_lateral_force_N.push_back(pad.R_WS.col(1).dot(spring_force_on_j(pad, st)));
            }
        }
    }
    Vector3d node_change(int node, const fem::FeState& st) const {
        return free_translation(fe_.system(), st.d, node) - free_translation(fe_.system(), gravity_.d, node);
    }
    // The force the spring-damper puts on its node j (the lower one: the sleeper of a pad), change from gravity.
    Vector3d spring_force_on_j(const fem::SpringDamper& sp, const fem::FeState& st) const {
        const VectorXd du = st.d - gravity_.d;
        return element_force(sp, fe_.system(), du, st.v);
    }
    // The load one side of a sleeper puts on the foundation (a beam sleeper: the springs of its half).
    double ballast_load(const SleeperMesh& sl, int side, const fem::FeState& st) const {
        double sum = 0.0;
        for (int sp : sl.ballast_springs[static_cast<std::size_t>(side)]) sum += vertical_load(sp, st);
        return sum;
    }
    double vertical_load(int spring, const fem::FeState& st) const {
        const fem::SpringDamper& sp = model_.fe.springs[static_cast<std::size_t>(spring)];
        return -element_force(sp, fe_.system(), st.d - gravity_.d, st.v).z();
    }
    void wheel(const WheelRailState& w, VehicleTrackWheelRecord& r) {
        r.Q_N.push_back(w.forces.force_T.z());
        r.Y_N.push_back(w.forces.force_T.y());
        r.rail_deflection_m.push_back(-(pts_.motion(w.rail, fe_.state()).u_W.z() - pts_.motion(w.rail, gravity_).u_W.z()));
    }
    const VehicleModel& vehicle_;
    const TrackFeModel& model_;
    const TrackSubsystem& fe_;
    const RailPoints& pts_;
    const WheelRailCoupling& coupling_;
    VehicleSubsystem& side_;
    const std::vector<WheelsetRailState>& start_;
    const VehicleTrackOptions& o_;
    VehicleTrackResult& out_;
    VehicleRecorder rec_;
    std::vector<WheelsetContact> contacts_;
    fem::FeState gravity_;
};

// The vehicle placed on the deflected track, per wheel (docs/vehicle-track.md "Start"): each
// wheelset (and its axleboxes, which the bearing keeps coaxial) displaced from its design position
// along its track frame's normal ζ by dz = (u_L + u_R)/2 and rolled about the track frame's ξ
// through its centre by θ = (u_L − u_R)/(2 b), so that its left / right wheel's contact moves by
// u_L / u_R along ζ (b: half the contact spacing); each bogie frame by the mean dz of its wheelsets
// along their mean ζ, every other body (the carbody) by the mean of all along the mean ζ of all
// (the rails sink along their ζ: RailSectionPose::dz_m is in the track frame; along world z a
// canted start would put each wheelset dz·sin φ aside of its rails). The suspension's change of
// load is the primary stiffness times the wheelsets' differences from their frame (µm: N).
// Returns the mean lowering (m, > 0 down).
double place_on_track(const VehicleModel& v, const std::vector<WheelsetRailState>& design, const std::vector<double>& uL,
                      const std::vector<double>& uR, double b_m, mbs::MbState& s) {
    const auto nb = static_cast<std::size_t>(v.mb.num_bodies());
    std::vector<double> dz(nb, 0.0), roll(nb, 0.0);
    std::vector<Vector3d> zeta(nb, Vector3d::Zero()), xi(nb, Vector3d::UnitX());
    std::vector<char> set(nb, 0);
    double mean = 0.0;
    Vector3d zeta_all = Vector3d::Zero();
    auto normal = [&](std::size_t k) -> Vector3d { return design[k].on_track.frame.R_WT.col(2); };
    auto lift = [&](std::size_t k) { return 0.5 * (uL[k] + uR[k]); };
    for (std::size_t k = 0; k < v.wheelsets.size(); ++k) {
        mean += lift(k) / static_cast<double>(v.wheelsets.size());
        zeta_all += normal(k);
        for (int body : {v.wheelsets[k].body, v.wheelsets[k].axleboxes})
            if (body >= 0) {
                const auto i = static_cast<std::size_t>(body);
                dz[i] = lift(k);
                roll[i] = (uL[k] - uR[k]) / (2.0 * b_m);
                zeta[i] = normal(k);
                xi[i] = design[k].on_track.frame.R_WT.col(0);
                set[i] = 1;
            }
    }
    for (std::size_t i = 0; i < v.frames.size(); ++i) {  // bogie i carries wheelsets 2i, 2i + 1 (models/vehicle.cpp)
        const auto f = static_cast<std::size_t>(v.frames[i]);
        dz[f] = 0.5 * (lift(2 * i) + lift(2 * i + 1));
        zeta[f] = (normal(2 * i) + normal(2 * i + 1)).normalized();
        set[f] = 1;
    }
    zeta_all.normalize();
    for (std::size_t i = 0; i < nb; ++i) {
        if (!set[i]) {
            dz[i] = mean;
            zeta[i] = zeta_all;
        }
        const auto o = 7 * static_cast<Eigen::Index>(i);
        // On level track ζ = e_z exactly: the same numbers as a lowering along world z.
        s.q.segment<3>(o) = v.initial.q.segment<3>(o) + dz[i] * zeta[i];
        if (roll[i] != 0.0) {
            const Eigen::Quaterniond p0(v.initial.q[o + 3], v.initial.q[o + 4], v.initial.q[o + 5], v.initial.q[o + 6]);
            const Eigen::Quaterniond p = Eigen::Quaterniond(Eigen::AngleAxisd(roll[i], xi[i])) * p0;
            s.q.segment<4>(o + 3) << p.w(), p.x(), p.y(), p.z();
        } else {
            s.q.segment<4>(o + 3) = v.initial.q.segment<4>(o + 3);
        }
    }
    return -mean;
}

// The wheel load Q of a wheel (the vertical force on it in the track frame: both contact points).
double wheel_load(const WheelsetRailState& w, int side) { return (side == 0 ? w.left : w.right).forces.force_T.z(); }

// Flexible start: the vehicle placed so that every wheel carries its rigid-rail static load
// `target` on the track state st (the static deflection under those loads): per wheelset a Newton
// iteration on the two wheels' ζ displacements (u_L, u_R) (place_on_track), its 2×2 Jacobian by
// forward differences, all wheelsets at once (their contacts are independent). Why per wheel: the
// start before it moved each wheelset by the mean of its two rails' vertical displacements without
// a roll and re-solved the track under the contact loads found; on the R 1000 m curve that ended
// on one wheel (212 / 0 kN against 55.3 / 55.3 kN, the rails re-solved under the unbalanced loads
// at 0.45 / 0.53 mm) — the contact point moves with the rail section's lateral displacement and
// roll as well (the rails spread by 37 / 65 µm there), and through the Hertz contact (≈ 1e9 N/m,
// far stiffer than the track) µm are kN. Starts from u = the rails' vertical displacement under
// each wheel (the flexible minus the rigid pose, irregularities excluded). Leaves the contact at
// the solution in c, and returns the largest |Q − Q_target| reached (N).
double seat_on_deflected_track(const VehicleModel& v, const RailPoints& pts, const fem::FeState& st,
                               const std::vector<WheelsetRailState>& target, std::vector<double>& uL, std::vector<double>& uR,
                               mbs::MbState& s, std::vector<WheelsetRailState>& c, double& lowering_m) {
    const std::size_t n = v.wheelsets.size();
    const contact::WheelRailPairConfig& pc = v.pair->config();
    const double b = 0.5 * (pc.flange_back_m + 2.0 * pc.tape_circle_from_flange_back_m);  // half the tape-circle spacing
    // [A] Converged when every wheel's load is within 1e-3 N of its target (1e-8 of a 55 kN
    // load: the contact's round-off in Q is ~1e-9 of it); 20 iterations at most (found: 3–4).
    constexpr double kTolerance_N = 1e-3, kStep_m = 1e-8;
    constexpr int kMaxIterations = 20;
    // A wheel lifted off (Q = 0: no slope) is lowered as if on a Hertz spring of 1e9 N/m [A].
    constexpr double kFallbackStiffness_N_m = 1e9;
    std::vector<WheelsetRailState> cl, cr;
    std::vector<double> ul(n), ur(n);
    double worst = 0.0;
    for (int it = 0; it <= kMaxIterations; ++it) {
        lowering_m = place_on_track(v, target, uL, uR, b, s);
        evaluate_wheel_rail(v, pts, true, s, st, c);
        worst = 0.0;
        for (std::size_t k = 0; k < n; ++k)
            for (int side = 0; side < 2; ++side)
                worst = std::max(worst, std::abs(wheel_load(c[k], side) - wheel_load(target[k], side)));
        if (worst <= kTolerance_N || it == kMaxIterations) break;
        for (std::size_t k = 0; k < n; ++k) {
            ul[k] = uL[k] + kStep_m;
            ur[k] = uR[k] + kStep_m;
        }
        mbs::MbState trial = s;
        place_on_track(v, target, ul, uR, b, trial);
        evaluate_wheel_rail(v, pts, true, trial, st, cl);
        place_on_track(v, target, uL, ur, b, trial);
        evaluate_wheel_rail(v, pts, true, trial, st, cr);
        for (std::size_t k = 0; k < n; ++k) {
            Eigen::Matrix2d J;  // ∂(Q_L, Q_R)/∂(u_L, u_R)
            for (int side = 0; side < 2; ++side) {
                J(side, 0) = (wheel_load(cl[k], side) - wheel_load(c[k], side)) / kStep_m;
                J(side, 1) = (wheel_load(cr[k], side) - wheel_load(c[k], side)) / kStep_m;
            }
            const Eigen::Vector2d r(wheel_load(c[k], 0) - wheel_load(target[k], 0), wheel_load(c[k], 1) - wheel_load(target[k], 1));
            Eigen::Vector2d du;
            if (J(0, 0) < 0.0 && J(1, 1) < 0.0 && std::abs(J.determinant()) > 1e-6 * std::abs(J(0, 0) * J(1, 1))) {
                du = -J.partialPivLu().solve(r);
            } else {  // a wheel without contact: each wheel on its own, the lifted one on the fallback spring
                for (int side = 0; side < 2; ++side)
                    du[side] = r[side] / (J(side, side) < 0.0 ? -J(side, side) : kFallbackStiffness_N_m);
            }
            uL[k] += du[0];
            uR[k] += du[1];
        }
    }
    return worst;
}

}  // namespace

void track_support_forces(const TrackFeModel& track, const fem::FeSystem& sys, const fem::FeState& s, const VectorXd& d_gravity,
                          double& pads_N, double& ballast_N) {
    const VectorXd du = s.d - d_gravity;
    pads_N = ballast_N = 0.0;
    for (const SleeperMesh& sl : track.sleepers)
        for (int side = 0; side < 2; ++side) {
            pads_N += carried_load(track.fe.springs[static_cast<std::size_t>(sl.pad[side])], sys, du, s.v);
            for (int sp : sl.ballast_springs[static_cast<std::size_t>(side)])
                ballast_N += carried_load(track.fe.springs[static_cast<std::size_t>(sp)], sys, du, s.v);
        }
}

VehicleTrackResult run_vehicle_track(const VehicleModel& vehicle, const geometry::RailGeometry& rails, const TrackFeModel& track,
                                     const VehicleTrackOptions& o) {
    check_layout_agrees(rails.layout(), *vehicle.pair, "vehicle-track run");
    if (!(o.fe_step_s > 0) || !(o.duration_s > 0) || o.record_every < 1 || o.exchange_every < 1)
        throw InputError("vehicle-track run", 0, "fe_step",
                         "the FE step, the duration, record_every and exchange_every must be > 0");
    const double exchange_s = o.fe_step_s * static_cast<double>(o.exchange_every);
    VehicleTrackResult res;
    const double cpu0 = thread_cpu_s();
    const bool flexible = o.mode == VehicleTrackMode::Flexible;
    TrackSubsystem fe(track, [] { return std::string("vehicle-track run"); });
    const RailPoints pts(track, fe.system(), rails);
    const VectorXd d_gravity = fe.static_displacement();

    // Start: the track static under the rigid-rail wheel loads; Flexible: the vehicle seated on it
    // per wheel (header, seat_on_deflected_track).
    mbs::MbState init = vehicle.initial;
    std::vector<WheelsetRailState> c;
    fem::FeState st;
    st.d = d_gravity;
    evaluate_wheel_rail(vehicle, pts, false, init, st, c);
    VectorXd f = VectorXd::Zero(fe.system().n);
    add_rail_loads(pts, c, f);
    st.d = fe.static_displacement(f);
    if (flexible) {
        // The vehicle seated per wheel on the deflected rails (seat_on_deflected_track), then the
        // track under the loads of that contact and the seat again: twice (their lateral forces and
        // moments differ from the rigid-rail ones by the rails' deflection).
        const std::vector<WheelsetRailState> target = c;
        std::vector<WheelsetRailState> design;
        evaluate_wheel_rail(vehicle, pts, true, init, st, design);
        std::vector<double> uL(c.size()), uR(c.size());
        for (std::size_t k = 0; k < c.size(); ++k) {
            uL[k] = design[k].left.pose.dz_m - target[k].left.pose.dz_m;
            uR[k] = design[k].right.pose.dz_m - target[k].right.pose.dz_m;
        }
        for (int pass = 0; pass < 2; ++pass) {
            res.start_load_error_N = seat_on_deflected_track(vehicle, pts, st, target, uL, uR, init, c, res.start_lowering_m);
            if (pass == 1) break;
            f.setZero();
            add_rail_loads(pts, c, f);
            st.d = fe.static_displacement(f);
        }
    }
    mbs::MbIntegratorOptions io = o.integrator;
    if (flexible && (io.max_step <= 0 || io.max_step > o.fe_step_s)) io.max_step = o.fe_step_s;
    const VehicleSide::Interface interface =
        flexible ? VehicleSide::Interface::TrackEvaluated : VehicleSide::Interface::RigidOnVehicle;
    const VehicleSide::LoadPredictor predictor =
        o.extrapolate_loads ? VehicleSide::LoadPredictor::Linear : VehicleSide::LoadPredictor::Hold;
    std::unique_ptr<VehicleSubsystem> vehicle_side;
    if (o.make_vehicle_side) {
        vehicle_side = o.make_vehicle_side(vehicle, init, interface, predictor, io, wheelset_loads(c));
    } else {
        auto in_process = std::make_unique<VehicleSide>(vehicle, init, interface, io, wheelset_loads(c));
        in_process->set_load_predictor(predictor);
        vehicle_side = std::move(in_process);
    }
    VehicleSubsystem& side = *vehicle_side;
    WheelRailCoupling coupling(side, fe, pts, flexible);
    coupling.set_extrapolated_start(o.extrapolated_start);
    TrackStepping stepping{o.fe_step_s, false, 0.0, o.exchange_every};
    stepping.lazy_base = true;  // the coupling does not read the trial in a step's first iteration
    stepping.influence_iterations = o.influence_iterations;
    // The substeps before the last held (set_substep_prediction(false)): extrapolated linearly they
    // were unstable already at a 0.2 ms exchange (docs/vehicle-track.md "Exchange interval").
    stepping.given_substep_loads = flexible && o.iterate_last_substep && o.exchange_every > 1 && o.extrapolate_loads;
    coupling.set_substep_prediction(false);
    stepping.active_margin_m = o.active_margin_m;
    stepping.active_hysteresis_m = o.active_hysteresis_m;
    stepping.active_from_m = std::numeric_limits<double>::infinity();
    stepping.active_to_m = -stepping.active_from_m;
    for (const WheelsetRailState& w : c) {
        stepping.active_from_m = std::min(stepping.active_from_m, w.on_track.s_m);
        stepping.active_to_m = std::max(stepping.active_to_m, w.on_track.s_m);
    }
    fe.start(st.d, stepping);

    for (const VehicleWheelset& w : vehicle.wheelsets) res.wheelsets.push_back(VehicleTrackWheelsetRecord{w.name, {}, {}, {}, {}, {}, {}});
    VehicleRunOptions ro;
    ro.sensors = o.sensors;
    ro.lift_gap_m = o.lift_gap_m;
    ro.climb_margin_m = o.climb_margin_m;
    for (double s : o.sections_m)
        if (!(s >= track.s_begin_m && s <= track.s_end_m))
            throw InputError("vehicle-track run", 0, "sections",
                             fmt::format("the section at s = {:.3f} m is off the flexible track ({:.3f} - {:.3f} m)", s,
                                         track.s_begin_m, track.s_end_m));
    res.track_dofs = fe.system().n;
    Records rec(vehicle, track, fe, pts, coupling, side, c, d_gravity, o, ro, res);
    sim::LeadingSubsystem* leading[] = {&side};
    sim::Coupling* couplings[] = {&coupling};
    sim::Recorder* recorders[] = {&rec};
    sim::LoopConfig cfg;
    cfg.steps = std::lround(o.duration_s / exchange_s);
    cfg.max_iterations = o.max_iterations;
    cfg.tolerance = o.tolerance_m;
    const sim::RunControl control(cfg.steps, nullptr, nullptr);
    sim::RunStatus status;
    res.loop = sim::run_time_loop(fe, leading, {}, couplings, recorders, cfg, control, status);
    rec.finish();
    res.records.complete = status.running();
    res.records.stop_reason = status.stop_reason;
    res.records.interrupted_by = status.interrupted_by;
    res.records.stats = side.stats();
    res.complete = status.running();
    res.stop_reason = status.stop_reason;
    res.track_solves = fe.solves();
    res.track_influence_columns = fe.influence_columns();
    res.track_active_dofs = fe.active_dofs();
    res.track_sections = fe.sections_built();
    res.vehicle = side.stats();
    res.track_d_end = fe.state().d;
    res.cpu_s = thread_cpu_s() - cpu0;
    res.records.cpu_s = res.cpu_s;
    rec.last_block();
    return res;
}

}  // namespace railcosim::models
