// Time series recorded by a run: plain data shared by the models that fill them and the writers in
// io (results.h5, CSV, VTK) that store them. SI units; positions along the track in metres from the
// first support of the first modelled span; vertical quantities along the track normal ζ.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace railcosim {

// The contact of one contact wire with a pantograph's strip (several in an overlap span, where two
// sections' wires touch the same strip, thesis §13.5). Same samples as the PantographRecord.
struct WireContactRecord {
    std::string name;                        // the contact wire (models::ContactWireChain::name)
    std::vector<double> force_N;             // this wire's contact force, raw
    std::vector<double> lateral_on_strip_m;  // its crossing of the strip line, from the strip centre (+ left);
                                             // beyond ±strip_length/2 when off the strip, NaN if none
    std::vector<int> in_contact;             // 1 while this wire presses on the strip
    std::vector<std::array<double, 3>> contact_point_W;  // on this wire's centreline, world, m (NaN if none)
};

struct PantographRecord {
    std::string name;
    // One sample per time step during the run (the assessment uses them all); the outputs keep
    // every RunResult::output_every-th (output.sample_interval, models::keep_output_samples).
    std::vector<double> time_s, position_m, force_N;
    std::vector<double> lateral_on_strip_m;  // contact point on the strip, from its centre (+ to the left)
    std::vector<double> head_height_m;       // strip surface above the running surface
    std::vector<std::array<double, 3>> contact_point_W;  // on the contact wire centreline, world, m
    // Kinematics of every stage (stage 0 = lowest), heights above the base along ζ.
    std::vector<std::vector<double>> stage_height_m, stage_velocity_m_s, stage_acceleration_m_s2;  // [stage][sample]
    // Every contact wire's own contact (catenary order). force_N above is their sum; lateral_on_strip_m
    // and contact_point_W are force-weighted means over the wires in contact (the one wire's values
    // when at most one presses). Empty for records that come from elsewhere (tests, tools).
    std::vector<WireContactRecord> wires;
};

// Something that happened during a run that the time series alone would hide.
//   "left_strip": a contact wire in contact with (or pressed into) a strip moved beyond the strip's
//   usable length (PantographConfig::strip_length) sideways: its contact is lost, not lifted off.
struct ContactEvent {
    std::string kind;        // "left_strip"
    std::string pantograph;  // PantographConfig::name
    std::string wire;        // contact-wire name
    double time_s = 0.0;
    double position_m = 0.0;  // pantograph (base) position along the track
    double lateral_m = 0.0;   // where the wire crosses the strip line, from the strip centre (+ left); NaN if unknown
};

struct SupportRecord {
    double s_m = 0.0;
    double max_uplift_m = 0.0;       // largest upward ζ displacement from the static position
    double max_uplift_time_s = 0.0;
};

// The catenary's state at a decimated rate (output.catenary_interval), for a selected node set.
struct CatenaryRecord {
    std::vector<int> nodes;                 // FE node indices recorded
    std::vector<std::array<double, 3>> node_position_W;  // their mesh (undeformed) positions
    std::vector<double> time_s;             // frame times
    // [frame][node][xyz], flattened: index (f * nodes.size() + k) * 3 + i; displacement from the mesh.
    std::vector<double> displacement_m, velocity_m_s, acceleration_m_s2;
    std::vector<double> dropper_force_N;    // [frame][dropper], flattened
    std::vector<double> support_uplift_m;   // [frame][support], ζ displacement from the static state
    // Line connectivity of the whole model for drawing (pairs of indices into `nodes`, or −1 when
    // an end is not recorded), and what each line is.
    std::vector<std::array<int, 2>> lines;
    std::vector<int> line_kind;             // 0 contact wire, 1 messenger, 2 dropper, 3 steady arm
};

}  // namespace railcosim
