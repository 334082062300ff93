// The run pipeline's own steps (src/app/pipeline.hpp) on hand-made records.
#include <gtest/gtest.h>

#include <vector>

#include "app/pipeline.hpp"
#include "models/simulation.hpp"

using namespace railcosim;

// A run stopped within its first step has one pantograph sample. Its filtered force is that sample
// (the low-pass of a constant is the constant); designing a filter for a sample rate the record
// does not have used to fail there and hide the run's own error behind an internal one.
TEST(Pipeline, FilteredForceOfASingleSampleIsTheSample) {
    Case c;  // analysis defaults: 20 Hz, order 4
    models::RunResult r;
    r.pantographs.resize(1);
    r.pantographs[0].time_s = {0.0};
    r.pantographs[0].force_N = {117.5};
    EXPECT_EQ(app::filtered_force(c, r, 0), std::vector<double>{117.5});
    r.pantographs[0].time_s.clear();
    r.pantographs[0].force_N.clear();
    EXPECT_TRUE(app::filtered_force(c, r, 0).empty());
}

// keep_output_samples keeps samples 0, every, 2·every, ... of every channel, the last partial
// stride included, and leaves a record alone for every <= 1.
TEST(Pipeline, KeepOutputSamplesThinsEveryChannelAlike) {
    models::PantographRecord rec;
    for (int i = 0; i < 11; ++i) {
        rec.time_s.push_back(i);
        rec.position_m.push_back(10.0 * i);
        rec.force_N.push_back(100.0 + i);
        rec.lateral_on_strip_m.push_back(-i);
        rec.head_height_m.push_back(5.0 + i);
        rec.contact_point_W.push_back({1.0 * i, 0.0, 0.0});
    }
    rec.stage_height_m = {rec.time_s, rec.force_N};
    rec.wires.resize(1);
    rec.wires[0].force_N = rec.force_N;
    rec.wires[0].lateral_on_strip_m = rec.lateral_on_strip_m;
    rec.wires[0].in_contact.assign(11, 1);
    rec.wires[0].contact_point_W = rec.contact_point_W;
    models::PantographRecord same = rec;
    models::keep_output_samples(same, 1);
    EXPECT_EQ(same.force_N, rec.force_N);
    models::keep_output_samples(rec, 4);
    const std::vector<double> t{0.0, 4.0, 8.0};
    EXPECT_EQ(rec.time_s, t);
    EXPECT_EQ(rec.force_N, (std::vector<double>{100.0, 104.0, 108.0}));
    EXPECT_EQ(rec.position_m, (std::vector<double>{0.0, 40.0, 80.0}));
    EXPECT_EQ(rec.head_height_m, (std::vector<double>{5.0, 9.0, 13.0}));
    EXPECT_EQ(rec.lateral_on_strip_m, (std::vector<double>{0.0, -4.0, -8.0}));
    ASSERT_EQ(rec.contact_point_W.size(), 3u);
    EXPECT_EQ(rec.contact_point_W[2][0], 8.0);
    EXPECT_EQ(rec.stage_height_m[0], t);
    EXPECT_EQ(rec.stage_height_m[1], rec.force_N);
    EXPECT_EQ(rec.wires[0].force_N, rec.force_N);
    EXPECT_EQ(rec.wires[0].in_contact.size(), 3u);
    EXPECT_EQ(rec.wires[0].contact_point_W.size(), 3u);
    std::vector<double> filtered{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
    models::keep_output_samples(filtered, 4);
    EXPECT_EQ(filtered, (std::vector<double>{1, 5, 9}));
}
