// Cost of the wheel–rail contact (issue 16 targets: one evaluation ≤ 20 µs, a 21-shift sweep ≤ 1 s).
//
//   ninja -C build railcosim_bench && ./build/bin/railcosim_bench --benchmark_filter=WheelRail
//
// Benchmarks (the Manchester pair of examples/wheel-rail/manchester.yaml: S1002 on UIC60 1:40):
//   BM_WheelRailEvaluationTwoPoints  one wheel: the online contact search + Hertz normal force +
//                                    Polach creep forces, at the loaded pose of the first shift
//                                    y ≥ 0 (steps of 0.1 mm) where a wheel touches its rail at two
//                                    points — for this pair already the centred wheelset (two tread
//                                    points, at 3.6° and 1.4°). Counter "points": must be 2.
//   BM_WheelRailEvaluationOnePoint   the same at y = 3 mm (one point on the left wheel).
//   BM_WheelRailSearchTwoPoints,     the contact search alone (find_wheel_contacts) at the same
//   BM_WheelRailSearchOnePoint       poses: the evaluation minus these is the normal contact and
//                                    creep forces (issue 18's profile of the contact cost).
//   BM_WheelRailSweep21              the whole computation of `railcosim wheelrail` for the
//                                    example's 21 shifts (load balance per shift, forces, Δr, the
//                                    EN 15302 conicity), without reading files or writing output.
#include <benchmark/benchmark.h>

#include <cmath>

#include "app/wheelrail.hpp"
#include "contact/wheelset_forces.hpp"
#include "io/wheelrail_case.hpp"

namespace {

using namespace railcosim;

struct Fixture {
    io::WheelRailCase c = io::load_wheelrail_case(RAILCOSIM_SOURCE_DIR "/examples/wheel-rail/manchester.yaml");
    contact::WheelRailPair pair = app::wheelrail_pair(c);
    contact::ContactMaterial material = app::wheelrail_material(c);
};

const Fixture& fixture() {
    static const Fixture f;
    return f;
}

// A pose with two contact points on the left wheel: the shift where the flange comes in, found
// by scanning the loaded solution of the sweep (the first shift with two points on one wheel).
contact::WheelsetPose two_point_pose(const Fixture& f, int& side) {
    for (double y = 0.0; y < 0.012; y += 0.0001) {
        const app::WheelRailShift s = app::wheelrail_shift(f.pair, f.c, f.material, y, 0.0);
        for (int w = 0; w < 2; ++w)
            if (s.wheel[w].count >= 2) {
                side = w;
                return s.pose;
            }
    }
    side = -1;
    return {};
}

void evaluation(benchmark::State& state, bool two_points, bool search_only = false) {
    const Fixture& f = fixture();
    int side = 0;
    contact::WheelsetPose pose;
    if (two_points) {
        pose = two_point_pose(f, side);
        if (side < 0) {
            state.SkipWithError("no pose with two contact points found");
            return;
        }
    } else {
        pose = app::wheelrail_shift(f.pair, f.c, f.material, 0.003, 0.0).pose;
    }
    contact::WheelsetMotion motion;
    motion.v_centre_T = Eigen::Vector3d(f.c.speed_mps, 0, 0);
    motion.omega_T = (f.c.speed_mps / f.c.nominal_radius_m) * (contact::wheelset_rotation(pose) * Eigen::Vector3d::UnitY());
    contact::WheelContacts contacts;
    contact::WheelForces forces;
    if (search_only) {
        for (auto _ : state) {
            contact::find_wheel_contacts(f.pair, side, pose, {}, contacts);
            benchmark::DoNotOptimize(contacts.points[0].penetration_m);
        }
        state.counters["points"] = contacts.count;
        return;
    }
    for (auto _ : state) {
        contact::find_wheel_contacts(f.pair, side, pose, {}, contacts);
        contact::wheel_forces(f.pair, contacts, side, pose, motion, f.material, forces);
        benchmark::DoNotOptimize(forces.force_T);
    }
    state.counters["points"] = forces.count;
    state.counters["Fz_N"] = forces.force_T.z();
}

void BM_WheelRailEvaluationTwoPoints(benchmark::State& state) { evaluation(state, true); }
void BM_WheelRailEvaluationOnePoint(benchmark::State& state) { evaluation(state, false); }
void BM_WheelRailSearchTwoPoints(benchmark::State& state) { evaluation(state, true, true); }
void BM_WheelRailSearchOnePoint(benchmark::State& state) { evaluation(state, false, true); }

void BM_WheelRailSweep21(benchmark::State& state) {
    const Fixture& f = fixture();
    std::size_t shifts = 0;
    for (auto _ : state) {
        const app::WheelRailSweep s = app::wheelrail_sweep(f.pair, f.c);
        shifts = s.shifts.size();
        benchmark::DoNotOptimize(s.conicity);
    }
    state.counters["shifts"] = static_cast<double>(shifts);
}

}  // namespace

BENCHMARK(BM_WheelRailEvaluationTwoPoints)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WheelRailEvaluationOnePoint)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WheelRailSearchTwoPoints)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WheelRailSearchOnePoint)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WheelRailSweep21)->Unit(benchmark::kMillisecond)->Iterations(3);
