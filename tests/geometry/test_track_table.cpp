// Track table CSV reader (src/geometry/track_table.hpp): a good file round-trips; every bad file
// gives an InputError naming the file, the line and the column.
#include "geometry/track_table.hpp"

#include "core/error.hpp"
#include "geometry/curved_track.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using railcosim::InputError;
using railcosim::geometry::read_track_table_csv;
using railcosim::geometry::TrackSample;

namespace {

class TrackTableCsv : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() / ("railcosim-track-table-" + std::to_string(::getpid()));
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string write(const std::string& name, const std::string& text) const {
        const std::string path = (dir_ / name).string();
        std::ofstream(path, std::ios::binary) << text;
        return path;
    }

    // Reads `text` from a file and expects an InputError at `line` whose key and message name
    // `column`; returns the message.
    std::string expect_error(const std::string& name, const std::string& text, int line, const std::string& column,
                             double gauge = 1.5) const {
        const std::string path = write(name, text);
        try {
            read_track_table_csv(path, gauge);
        } catch (const InputError& e) {
            const std::string what = e.what();
            std::printf("  %s\n", what.c_str());
            EXPECT_EQ(e.file(), path) << what;
            EXPECT_EQ(e.line(), line) << what;
            const std::string where = line > 0 ? fmt::format("{}:{}:", path, line) : path + ":";
            EXPECT_EQ(what.rfind(where, 0), 0u) << what;
            EXPECT_NE(what.find(column), std::string::npos) << "message does not name column " << column << ": " << what;
            return what;
        }
        ADD_FAILURE() << name << ": no InputError";
        return {};
    }

    fs::path dir_;
};

}  // namespace

TEST_F(TrackTableCsv, GoodFileRoundTrips) {
    std::vector<TrackSample> table;
    for (int i = 0; i <= 50; ++i) {
        const double s = 12.5 * i + 0.1;
        table.push_back({s, std::sin(0.1 * i) / 900.0, -0.05 * std::cos(0.05 * i), 30.0 + 0.004 * s});
    }
    std::string text = "# a track table\n\n s_m , curvature_1pm,cant_rad ,elevation_m\r\n";
    for (std::size_t i = 0; i < table.size(); ++i) {
        const TrackSample& r = table[i];
        if (i == 7) text += "   # a comment between rows\n";
        text += fmt::format("{},{},{},{}\r\n", r.s_m, r.curvature_1pm, r.cant_rad, r.z_m);  // shortest round-trip form
    }
    const std::vector<TrackSample> back = read_track_table_csv(write("good.csv", "\xEF\xBB\xBF" + text), 1.5);
    ASSERT_EQ(back.size(), table.size());
    for (std::size_t i = 0; i < table.size(); ++i) {
        EXPECT_EQ(back[i].s_m, table[i].s_m) << i;
        EXPECT_EQ(back[i].curvature_1pm, table[i].curvature_1pm) << i;
        EXPECT_EQ(back[i].cant_rad, table[i].cant_rad) << i;
        EXPECT_EQ(back[i].z_m, table[i].z_m) << i;
    }
    // and it builds a track; the table's elevation enters through its differences (the start of
    // the centreline is origin_W), so the absolute level needs origin_W.z = the first elevation.
    const railcosim::geometry::CurvedTrack track(back, 0.5, 0.0, Eigen::Vector3d(0.0, 0.0, back.front().z_m));
    EXPECT_NEAR(track.frame(100.0).p_W.z(), 30.0 + 0.004 * 100.0, 1e-9);
}

// radius_m (0 or empty: straight, sign + left), cross_level_m → φ = asin(h/gauge), elevation
// optional (0), columns in any order, a leading '+'.
TEST_F(TrackTableCsv, RadiusAndCrossLevelColumns) {
    const double gauge = 1.5;
    const auto t = read_track_table_csv(write("radius.csv", "cross_level_m,radius_m,s_m\n"
                                                            "0,,0\n"
                                                            "+0.15,0,10\n"
                                                            "-0.075,-1200,20\n"
                                                            "0.1,800,30\n"),
                                        gauge);
    ASSERT_EQ(t.size(), 4u);
    EXPECT_EQ(t[0].curvature_1pm, 0.0);
    EXPECT_EQ(t[1].curvature_1pm, 0.0);
    EXPECT_DOUBLE_EQ(t[2].curvature_1pm, -1.0 / 1200.0);
    EXPECT_DOUBLE_EQ(t[3].curvature_1pm, 1.0 / 800.0);
    EXPECT_DOUBLE_EQ(t[1].cant_rad, std::asin(0.1));
    EXPECT_DOUBLE_EQ(t[2].cant_rad, -std::asin(0.05));
    for (const auto& r : t) EXPECT_EQ(r.z_m, 0.0);
    EXPECT_EQ(t[3].s_m, 30.0);
    // The track built from it: on level track, the angle between ζ and world z is the cant.
    const railcosim::geometry::CurvedTrack track(t);
    EXPECT_NEAR(std::acos(track.frame(10.0).normal().z()), std::asin(0.15 / gauge), 1e-12);
    EXPECT_NEAR(track.frame(10.0).lateral().z(), 0.1, 1e-12);  // h > 0: left rail higher, η tilts up
}

TEST_F(TrackTableCsv, EveryBadFileNamesFileLineAndColumn) {
    const std::string ok_header = "s_m,curvature_1pm,cant_rad,elevation_m\n";
    std::printf("error messages:\n");
    expect_error("unknown.csv", "# header next\ns_m,curvature_1pm,cant_rad,height_m\n0,0,0,0\n1,0,0,0\n", 2, "height_m");
    expect_error("missing_s.csv", "curvature_1pm,cant_rad\n0,0\n1,0\n", 1, "s_m");
    expect_error("missing_curv.csv", "s_m,cant_rad\n0,0\n1,0\n", 1, "curvature_1pm");
    expect_error("missing_cant.csv", "s_m,radius_m\n0,0\n1,0\n", 1, "cant_rad");
    expect_error("both_curv.csv", "s_m,curvature_1pm,radius_m,cant_rad\n0,0,0,0\n1,0,0,0\n", 1, "radius_m");
    expect_error("both_cant.csv", "s_m,curvature_1pm,cant_rad,cross_level_m\n0,0,0,0\n1,0,0,0\n", 1, "cross_level_m");
    expect_error("duplicate.csv", "s_m,curvature_1pm,cant_rad,s_m\n0,0,0,0\n1,0,0,1\n", 1, "s_m");
    expect_error("not_number.csv", ok_header + "0,0,0,0\n\n10,1e-3x,0,0\n", 4, "curvature_1pm");
    expect_error("empty_cell.csv", ok_header + "0,0,0,0\n10,0,,0\n", 3, "cant_rad");
    expect_error("nan_cell.csv", ok_header + "0,0,0,0\n10,0,0,nan\n", 3, "elevation_m");
    expect_error("double_sign.csv", ok_header + "0,0,0,0\n10,+-1,0,0\n", 3, "curvature_1pm");
    expect_error("decreasing.csv", ok_header + "0,0,0,0\n10,0,0,0\n10,0,0,0\n", 4, "s_m");
    expect_error("backwards.csv", ok_header + "0,0,0,0\n10,0,0,0\n# x\n5,0,0,0\n", 5, "s_m");
    expect_error("cross_level.csv", "s_m,curvature_1pm,cross_level_m\n0,0,0\n10,0,1.5\n", 3, "cross_level_m", 1.5);
    expect_error("cross_level_neg.csv", "s_m,curvature_1pm,cross_level_m\n0,0,0\n10,0,-2\n", 3, "cross_level_m", 1.5);
    expect_error("short_row.csv", ok_header + "0,0,0,0\n10,0,0\n", 3, "elevation_m");
    expect_error("long_row.csv", ok_header + "0,0,0,0\n10,0,0,0,7\n", 3, "column 5");
    expect_error("one_row.csv", ok_header + "0,0,0,0\n", 2, "at least 2 rows");
    expect_error("empty.csv", "# nothing\n", 0, "no header");
    // a missing file
    const std::string nowhere = (dir_ / "no-such-table.csv").string();
    try {
        read_track_table_csv(nowhere, 1.5);
        ADD_FAILURE() << "no InputError for a missing file";
    } catch (const InputError& e) {
        std::printf("  %s\n", e.what());
        EXPECT_EQ(e.file(), nowhere);
        EXPECT_NE(std::string(e.what()).find(nowhere), std::string::npos);
    }
    EXPECT_THROW(read_track_table_csv(write("g.csv", ok_header + "0,0,0,0\n1,0,0,0\n"), 0.0), std::invalid_argument);
}

// The example of docs/geometry.md §2, parsed from memory.
TEST(TrackTableCsvText, DocumentationExample) {
    const auto t = railcosim::geometry::parse_track_table_csv(
        "# s_m: arc length; radius_m: + left, 0 or empty = straight; cross_level_m over gauge_m\n"
        "s_m,radius_m,cross_level_m,elevation_m\n"
        "0,,0,102.5\n"
        "200,4000,0.09,102.5\n"
        "3200,4000,0.09,110.0\n"
        "3400,0,0,110.5\n",
        "doc.csv", 1.5);
    ASSERT_EQ(t.size(), 4u);
    EXPECT_DOUBLE_EQ(t[1].curvature_1pm, 1.0 / 4000.0);
    EXPECT_DOUBLE_EQ(t[2].cant_rad, std::asin(0.06));
    EXPECT_EQ(t[3].z_m, 110.5);
    EXPECT_THROW(railcosim::geometry::parse_track_table_csv("s_m,radius_m,cant_rad\n0,0,0\n", "x.csv", 1.5), InputError);
}
