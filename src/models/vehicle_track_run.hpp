// A railway vehicle on a track through the one time loop (sim/time_loop.hpp; docs/vehicle-track.md;
// thesis §18.5–18.6): the vehicle (models/vehicle_side.hpp) leads each step on CVODE, the track
// (models/track_subsystem.hpp) follows on Newmark with its fixed step, the wheel–rail contact
// (models/wheel_rail_coupling.hpp) couples them. The thesis's three modes:
//   (a) standalone multibody on rigid track: models/vehicle_run.hpp (run_vehicle), no track model;
//   (b) VehicleTrackMode::RigidCosim: co-simulation with the FE displacements ignored — the track
//       is loaded and integrated, the contact sees rigid rails (evaluated by the vehicle, no lag);
//   (c) VehicleTrackMode::Flexible: co-simulation with the flexible track, the contact on the
//       deformed rails, the vehicle under the loads of the last committed step.
//
// Start (Flexible): the track at rest under gravity and the static (rigid-rail) wheel loads, the
// vehicle seated on it per wheel — each wheelset lowered and rolled so that each of its wheels
// carries its static load on the deflected rails, the bogie frames and the carbody lowered by the
// mean of their wheelsets — then the track under the loads of that contact and the seat again, so
// the run starts at the coupled static equilibrium rather than dropping the vehicle by a millimetre
// or (on a curve, where the two rails deflect differently) onto one wheel. RigidCosim: the vehicle
// at its design position, the track static under the rigid-rail wheel loads.
//
// Records every `record_every` FE steps: per wheelset its track-relative y, z, yaw and per wheel
// Q, Y and the rail deflection under the wheel (downward, from the track's static state under
// gravity alone, at the rail beam's axis); the vertical pad and ballast forces summed over the
// track (their change from the gravity state, + carrying load downward).
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mbs/integrator.hpp"
#include "models/track_fe.hpp"
#include "models/track_subsystem.hpp"
#include "models/vehicle.hpp"
#include "models/vehicle_run.hpp"
#include "models/vehicle_side.hpp"
#include "sim/time_loop.hpp"

namespace railcosim::models {

enum class VehicleTrackMode { RigidCosim, Flexible };

struct VehicleTrackResult;

struct VehicleTrackOptions {
    VehicleTrackMode mode = VehicleTrackMode::Flexible;
    double duration_s = 0.1;
    double fe_step_s = 1.0e-4;   // the track's Newmark step
    long record_every = 10;      // exchanges between records
    // FE steps per vehicle–track exchange (the exchange interval is exchange_every · fe_step_s):
    // the track's substeps' loads: iterate_last_substep (TrackStepping::substeps).
    int exchange_every = 1;
    // Flexible, exchange_every > 1, extrapolate_loads: the substeps before the last take the last
    // exchange's loads at the wheels' interpolated rail points, integrated once; only the last
    // substep is iterated (TrackStepping::given_substep_loads, WheelRailCoupling::
    // set_substep_prediction). false, or the loads held on the vehicle side: every substep under the
    // iteration's loads held at the exchange's end positions, all substeps re-integrated per
    // iteration (the former). [A] Not with held loads: there the FE-step halving of
    // VehicleTrackLong.HalvingTheFeStepAndTheExchangeInterval moved 0.54 % with it (0.24 % without;
    // with the loads extrapolated 0.12 % with it, 0.30–0.38 % without).
    bool iterate_last_substep = true;
    // Flexible: the wheel loads over an exchange extrapolated linearly from the last two exchanges
    // (thesis §18.5) instead of held (VehicleSide::LoadPredictor; docs/vehicle-track.md).
    bool extrapolate_loads = true;  // [A] the more accurate (VehicleTrackLong.HalvingTheFeStepAndTheExchangeInterval)
    // Flexible: the iteration of an exchange starts from the rail loads extrapolated from the last
    // two exchanges (WheelRailCoupling::set_extrapolated_start) instead of the last one's. [A] on:
    // the same fixed point, 2.49 against 4.56 iterations per exchange, CPU × 0.54, σ(Q) +0.06 %
    // (VehicleTrackLong.LongerExchangeAndExtrapolatedIterationStart; docs/vehicle-track.md "Cost").
    bool extrapolated_start = true;
    // Moving active track section (TrackStepping::active_margin_m; 0 = the whole track): the FE
    // track integrated only within this margin of the wheels (both sides), moved every
    // active_hysteresis_m of travel. [A] 15 m: at 8 m the wheel forces differ from the whole
    // track's by 1.3e-5 of Q (VehicleTrackCosim.ActiveSectionAgreesWithTheFullTrack).
    double active_margin_m = 15.0;
    double active_hysteresis_m = 10.0;
    // The iterations after an exchange's first without a solve: the rail under the wheels from
    // the first iteration's solve and the cached influence columns of the loaded DOFs
    // (TrackStepping::influence_iterations; exchange_every 1). The same fixed point to round-off
    // and fewer solves, but dearer on the track meshes here (2026-12-25: 1.06 new columns per
    // exchange at 10 rail nodes per metre, each column 43 % of the DOFs wide, so the whole trial's
    // assembly costs more than the solves it saves; docs/vehicle-track.md "Cost"): off.
    bool influence_iterations = false;
    int max_iterations = 20;
    double tolerance_m = 1e-10;  // on the change of the rail DOFs under the wheels between iterations
    // The vehicle's CVODE; in Flexible mode its max_step is capped at fe_step_s (thesis §18.5.3:
    // the vehicle's step must not be larger than the track's).
    mbs::MbIntegratorOptions integrator = VehicleRunOptions::default_integrator();
    // The vehicle's records (VehicleTrackResult::records, the rigid-track run's VehicleRecorder):
    // its accelerometers and derailment criteria (a derailment stops the run at the next step).
    std::vector<VehicleRunOptions::Sensor> sensors;
    double lift_gap_m = VehicleRunOptions{}.lift_gap_m, climb_margin_m = VehicleRunOptions{}.climb_margin_m;
    // Track sections recorded (arc positions, m): the rail at s, the sleeper nearest to s.
    std::vector<double> sections_m;
    // Called after each record with the time reached and the run's duration (progress bars).
    std::function<void(double t_s, double total_s)> progress;
    // Streaming (as VehicleRunOptions::on_block): with on_block set, every block_outputs records
    // (and once more after the last) the result with the records so far (records, sections,
    // under_wheels, pads_sum_N, ballast_sum_N) is handed to on_block, then those and the tests'
    // records (t_s ... ballast_force_N) are cleared: the run's memory does not grow with its length.
    std::function<void(VehicleTrackResult&)> on_block;
    std::size_t block_outputs = 4096;
    // Makes the vehicle side from VehicleSide's constructor arguments and load predictor; empty: a
    // VehicleSide in this process. `--cosim processes` passes one that returns a proxy of a
    // VehicleSide in a second process (models/vehicle_side_proxy.hpp).
    std::function<std::unique_ptr<VehicleSubsystem>(const VehicleModel& model, const mbs::MbState& initial,
                                                    VehicleSide::Interface interface,
                                                    VehicleSide::LoadPredictor predictor,
                                                    const mbs::MbIntegratorOptions& options,
                                                    const std::vector<WheelsetLoad>& start_loads)>
        make_vehicle_side;
};

// A track section's record (VehicleTrackOptions::sections_m): the rail at the section's s and the
// sleeper nearest to it, per side (0 left, 1 right). Displacements are the change from the track's
// static state under gravity alone (m; vertical along the track frame's ζ at s, + up; lateral
// along η, + left); forces the vertical (world z) load the pad and the ballast carry downward,
// change from the gravity state (N, + compressive; spring and damper), and the pad's lateral force
// along its η axis (the inclined rail frame; + on the rail toward +η).
struct TrackSectionRecord {
    double s_m = 0.0, sleeper_s_m = 0.0;
    struct Side {
        std::vector<double> rail_vertical_m, rail_lateral_m, sleeper_vertical_m, ballast_vertical_m;  // ballast: with a subgrade only
        std::vector<double> pad_force_N, pad_lateral_force_N, ballast_force_N;
    };
    std::array<Side, 2> side;
};

// The track under one wheel: the rail deflection at the wheel's rail point (downward along ζ, from
// the gravity state), and the vertical pad and ballast forces of the sleeper nearest to the wheel
// on its side (as TrackSectionRecord).
struct TrackUnderWheelRecord {
    std::vector<double> rail_deflection_m, pad_force_N, ballast_force_N;
};

struct VehicleTrackWheelRecord {
    std::vector<double> Q_N, Y_N, rail_deflection_m;
};

struct VehicleTrackWheelsetRecord {
    std::string name;
    std::vector<double> s_m, y_m, z_m, yaw_rad;  // s: arc position of the axle centre
    VehicleTrackWheelRecord left, right;
};

struct VehicleTrackResult {
    // The vehicle's records at t = 0 and every record_every FE steps, as a rigid-track run gives
    // them (the contact of the run's coupling), and aligned with them the track's records.
    VehicleRunResult records;
    std::vector<TrackSectionRecord> sections;
    std::vector<std::array<TrackUnderWheelRecord, 2>> under_wheels;  // per wheelset: left, right
    std::vector<double> pads_sum_N, ballast_sum_N;                    // as pad_force_N, ballast_force_N
    long track_dofs = 0;
    // The records below (t_s ... ballast_force_N) are of the steps after t = 0 only (the tests').
    std::vector<double> t_s;
    std::vector<VehicleTrackWheelsetRecord> wheelsets;
    std::vector<double> pad_force_N, ballast_force_N;  // Σ vertical, change from the gravity state
    sim::LoopStats loop;
    long track_solves = 0;
    long track_influence_columns = 0;  // of track_solves: influence columns (VehicleTrackOptions::influence_iterations)
    long track_active_dofs = 0, track_sections = 0;  // the last active section's DOFs, sections built
    mbs::MbIntegratorStats vehicle;
    double start_lowering_m = 0.0;  // how far the vehicle was lowered onto the deflected track (mean of the wheelsets)
    // Flexible: the largest |Q − Q_static| of a wheel at t = 0 after the per-wheel seat (N; the seat
    // converges to 1e-3 N, a larger value is its iteration's residual after 20 iterations).
    double start_load_error_N = 0.0;
    bool complete = true;
    std::string stop_reason;
    double cpu_s = 0.0;
    Eigen::VectorXd track_d_end;  // the track's final displacement (determinism checks)
};

// Runs `vehicle` (built on the track geometry of `rails`) on the track `track` (built on `rails`).
// InputError when the rails' layout differs from the vehicle's wheel–rail pair.
VehicleTrackResult run_vehicle_track(const VehicleModel& vehicle, const geometry::RailGeometry& rails,
                                     const TrackFeModel& track, const VehicleTrackOptions& options);

// Vertical force sums of the track's pads and ballast springs at state s (with velocities: damping
// included), minus those at the gravity state d_gravity (at rest). Pads: rail node → sleeper;
// ballast: sleeper → ground or ballast mass. + = compressive (carrying a load downward).
void track_support_forces(const TrackFeModel& track, const fem::FeSystem& sys, const fem::FeState& s,
                          const Eigen::VectorXd& d_gravity, double& pads_N, double& ballast_N);

}  // namespace railcosim::models
