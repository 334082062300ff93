// A 10 km line of the kind the geometry benchmark builds (bench/bench_geometry.cpp has its own
// copy): straights, clothoids with linear cant ramps, arcs both ways (R = 4000 m left, 3000 m
// right), grades joined by parabolic vertical curves (sag R_v = 30 km, crest R_v = 20 km, and one
// on an arc), all with continuous curvature, cant and grade. Joints (arc length, m) in `joints`.
#pragma once

#include "geometry/curved_track.hpp"

#include <vector>

namespace railcosim::geometry::testing {

inline std::vector<Segment> realistic_line_segments() {
    using K = Segment::Kind;
    const double kl = 1.0 / 4000.0, kr = -1.0 / 3000.0;  // left (+) and right (−) arcs
    const double cl = -0.06, cr = 0.08;                  // cant: a left curve is canted with φ < 0
    return {
        {K::Straight, 1000.0, 0.0, 0.0, 0.0, {}},
        {K::Clothoid, 200.0, kl, cl, 0.0, {}},
        {K::Arc, 3000.0, kl, cl, 0.0, {}},
        {K::Clothoid, 200.0, 0.0, 0.0, 0.0, {}},
        {K::Straight, 300.0, 0.0, 0.0, 0.0, 0.01},      // sag vertical curve 0 -> 10 ‰
        {K::Straight, 900.0, 0.0, 0.0, 0.01, {}},
        {K::Straight, 300.0, 0.0, 0.0, 0.01, -0.005},   // crest 10 -> -5 ‰
        {K::Clothoid, 250.0, kr, cr, -0.005, {}},
        {K::Arc, 2000.0, kr, cr, -0.005, {}},
        {K::Arc, 500.0, kr, cr, -0.005, 0.0},           // vertical curve on the arc
        {K::Clothoid, 250.0, 0.0, 0.0, 0.0, {}},
        {K::Straight, 1100.0, 0.0, 0.0, 0.0, {}},
    };
}

inline std::vector<double> realistic_line_joints() {
    std::vector<double> j;
    double s = 0.0;
    for (const Segment& g : realistic_line_segments()) j.push_back(s += g.length_m);
    j.pop_back();  // the end of the line is not a joint
    return j;
}

}  // namespace railcosim::geometry::testing
