#include "core/units.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace u = railcosim::units;
namespace dim = railcosim::units::dim;

namespace {

std::string error_of(std::string_view text, const u::Dimension& d) {
    try {
        u::parse(text, d);
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "(no error)";
}

}  // namespace

TEST(Units, DimensionAlgebra) {
    EXPECT_EQ(dim::force, dim::mass * dim::acceleration);
    EXPECT_EQ(dim::stiffness, dim::force / dim::length);
    EXPECT_EQ(dim::damping, dim::force * dim::time / dim::length);
    EXPECT_EQ(dim::bending_stiffness, dim::force * dim::area);
    EXPECT_EQ(dim::pressure, dim::force / dim::area);
    EXPECT_EQ(dim::velocity, dim::length / dim::time);
    EXPECT_EQ(dim::frequency, dim::inverse_time);
    EXPECT_EQ(dim::area, dim::length.pow(2));
    EXPECT_NE(dim::angular_velocity, dim::frequency);  // rad is its own dimension
    EXPECT_NE(dim::angle, dim::dimensionless);
    EXPECT_TRUE(dim::dimensionless.is_dimensionless());
    EXPECT_TRUE((dim::length / dim::length).is_dimensionless());
}

TEST(Units, DimensionToString) {
    EXPECT_EQ(dim::force.to_string(), "N");
    EXPECT_EQ(dim::stiffness.to_string(), "N/m");
    EXPECT_EQ(dim::damping.to_string(), "N*s/m");
    EXPECT_EQ(dim::bending_stiffness.to_string(), "N*m^2");
    EXPECT_EQ(dim::pressure.to_string(), "N/m^2");
    EXPECT_EQ(dim::mass.to_string(), "kg");
    EXPECT_EQ(dim::mass_per_length.to_string(), "kg/m");
    EXPECT_EQ(dim::velocity.to_string(), "m/s");
    EXPECT_EQ(dim::acceleration.to_string(), "m/s^2");
    EXPECT_EQ(dim::frequency.to_string(), "1/s");
    EXPECT_EQ(dim::angle.to_string(), "rad");
    EXPECT_EQ(dim::angular_velocity.to_string(), "rad/s");
    EXPECT_EQ(dim::dimensionless.to_string(), "1");
    EXPECT_EQ((dim::force / dim::length.pow(1.5)).to_string(), "N/m^1.5");
    // to_string is parseable and has scale 1
    for (const auto& d : {dim::force, dim::damping, dim::bending_stiffness, dim::pressure, dim::mass_per_length,
                          dim::frequency, dim::angular_velocity, dim::force / dim::length.pow(1.5)}) {
        EXPECT_EQ(u::parse("2.5 " + d.to_string(), d), 2.5) << d.to_string();
    }
}

TEST(Units, ParsesTheCaseFileExamples) {
    EXPECT_DOUBLE_EQ(u::parse("300 km/h", dim::velocity), 300.0 / 3.6);
    EXPECT_DOUBLE_EQ(u::parse("22 kN", dim::force), 22000.0);
    EXPECT_DOUBLE_EQ(u::parse("1.35 kg/m", dim::mass_per_length), 1.35);
    EXPECT_DOUBLE_EQ(u::parse("195 N*m^2", dim::bending_stiffness), 195.0);
    EXPECT_DOUBLE_EQ(u::parse("195 N·m²", dim::bending_stiffness), 195.0);
    EXPECT_DOUBLE_EQ(u::parse("195 N⋅m^2", dim::bending_stiffness), 195.0);
    EXPECT_DOUBLE_EQ(u::parse("195 N m^2", dim::bending_stiffness), 195.0);  // a space multiplies
    EXPECT_DOUBLE_EQ(u::parse("50 kN/m", dim::stiffness), 50000.0);
    EXPECT_DOUBLE_EQ(u::parse("100 N·s/m", dim::damping), 100.0);
    EXPECT_DOUBLE_EQ(u::parse("100 N*s/m", dim::damping), 100.0);
    EXPECT_DOUBLE_EQ(u::parse("0.0125 1/s", dim::inverse_time), 0.0125);
    EXPECT_DOUBLE_EQ(u::parse("1e-4 s", dim::time), 1e-4);
    EXPECT_DOUBLE_EQ(u::parse("150 mm^2", dim::area), 150e-6);
    EXPECT_DOUBLE_EQ(u::parse("150 mm²", dim::area), 150e-6);
    EXPECT_DOUBLE_EQ(u::parse("120 GPa", dim::pressure), 120e9);
    EXPECT_DOUBLE_EQ(u::parse("20 Hz", dim::frequency), 20.0);
    EXPECT_DOUBLE_EQ(u::parse("20 Hz", dim::inverse_time), 20.0);
    EXPECT_DOUBLE_EQ(u::parse("5 mm", dim::length), 0.005);
    EXPECT_DOUBLE_EQ(u::parse("-10 deg", dim::angle), -10.0 * std::numbers::pi / 180.0);
    EXPECT_DOUBLE_EQ(u::parse("-10°", dim::angle), -10.0 * std::numbers::pi / 180.0);
    EXPECT_DOUBLE_EQ(u::parse("0.5 ms", dim::time), 5e-4);
    EXPECT_DOUBLE_EQ(u::parse("1.5e5 N/m^1.5", dim::force / dim::length.pow(1.5)), 1.5e5);
    EXPECT_DOUBLE_EQ(u::parse("1 N/mm^1.5", dim::force / dim::length.pow(1.5)), std::pow(1e3, 1.5));
}

TEST(Units, PrefixesAndUnits) {
    EXPECT_DOUBLE_EQ(u::parse("1 km", dim::length), 1000.0);
    EXPECT_DOUBLE_EQ(u::parse("1 cm", dim::length), 0.01);
    EXPECT_DOUBLE_EQ(u::parse("1 um", dim::length), 1e-6);
    EXPECT_DOUBLE_EQ(u::parse("1 µm", dim::length), 1e-6);   // micro sign U+00B5
    EXPECT_DOUBLE_EQ(u::parse("1 μm", dim::length), 1e-6);   // Greek mu U+03BC
    EXPECT_DOUBLE_EQ(u::parse("1 nm", dim::length), 1e-9);
    EXPECT_DOUBLE_EQ(u::parse("1 Mm", dim::length), 1e6);
    EXPECT_DOUBLE_EQ(u::parse("1 Gm", dim::length), 1e9);
    EXPECT_EQ(u::parse("15 kg", dim::mass), 15.0);            // exact: kg is the SI unit
    EXPECT_DOUBLE_EQ(u::parse("195 g", dim::mass), 0.195);
    EXPECT_DOUBLE_EQ(u::parse("2 min", dim::time), 120.0);
    EXPECT_DOUBLE_EQ(u::parse("1 h", dim::time), 3600.0);
    EXPECT_DOUBLE_EQ(u::parse("3 MN", dim::force), 3e6);
    EXPECT_DOUBLE_EQ(u::parse("3 mN", dim::force), 3e-3);
    EXPECT_DOUBLE_EQ(u::parse("2 kPa", dim::pressure), 2000.0);
    EXPECT_DOUBLE_EQ(u::parse("2 N/mm^2", dim::pressure), 2e6);
    EXPECT_DOUBLE_EQ(u::parse("1 kHz", dim::frequency), 1000.0);
    EXPECT_DOUBLE_EQ(u::parse("5 mrad", dim::angle), 5e-3);
    EXPECT_DOUBLE_EQ(u::parse("1 rad/s", dim::angular_velocity), 1.0);
    EXPECT_DOUBLE_EQ(u::parse("90 deg/s", dim::angular_velocity), std::numbers::pi / 2);
    EXPECT_DOUBLE_EQ(u::parse("9.81 m/s^2", dim::acceleration), 9.81);
    EXPECT_DOUBLE_EQ(u::parse("9.81 m*s^-2", dim::acceleration), 9.81);
    EXPECT_DOUBLE_EQ(u::parse("9.81 m s⁻²", dim::acceleration), 9.81);
    EXPECT_DOUBLE_EQ(u::parse("1 kg/m*s", dim::mass / dim::length / dim::time), 1.0);  // kg/(m*s)
    EXPECT_DOUBLE_EQ(u::parse("50 kN*m^-1", dim::stiffness), 5e4);
    EXPECT_DOUBLE_EQ(u::parse("2 m^0.5", dim::length.pow(0.5)), 2.0);
    EXPECT_DOUBLE_EQ(u::parse("100 km/h", dim::velocity), 100.0 / 3.6);
    EXPECT_DOUBLE_EQ(u::parse("1 km/min", dim::velocity), 1000.0 / 60.0);
}

TEST(Units, NumbersAndWhitespace) {
    EXPECT_EQ(u::parse("  22 kN  ", dim::force), 22000.0);
    EXPECT_EQ(u::parse("22kN", dim::force), 22000.0);
    EXPECT_EQ(u::parse("+5 m", dim::length), 5.0);
    EXPECT_EQ(u::parse("-0.2 m", dim::length), -0.2);
    EXPECT_EQ(u::parse(".5 m", dim::length), 0.5);
    EXPECT_EQ(u::parse("5. m", dim::length), 5.0);
    EXPECT_EQ(u::parse("1E3 N", dim::force), 1000.0);
    EXPECT_EQ(u::parse("22 kN / m", dim::stiffness), 22000.0);
    EXPECT_EQ(u::parse("100 N * s / m", dim::damping), 100.0);
}

TEST(Units, DimensionlessValues) {
    EXPECT_EQ(u::parse("0.3", dim::dimensionless), 0.3);
    EXPECT_EQ(u::parse("30 %", dim::dimensionless), 0.3);
    EXPECT_EQ(u::parse("30%", dim::dimensionless), 0.3);
    EXPECT_EQ(u::parse("1 m/m", dim::dimensionless), 1.0);
    EXPECT_EQ(u::parse("2 1", dim::dimensionless), 2.0);
    EXPECT_THROW(u::parse("3 m", dim::dimensionless), std::invalid_argument);
    EXPECT_THROW(u::parse("3 deg", dim::dimensionless), std::invalid_argument);
    EXPECT_THROW(u::parse("30 %", dim::length), std::invalid_argument);
}

TEST(Units, CorrectlyRoundedConversions) {
    // SI-prefixed units convert with one correctly rounded operation.
    EXPECT_EQ(u::parse("150 mm^2", dim::area), 150.0 / 1e6);
    EXPECT_EQ(u::parse("0.5 ms", dim::time), 0.5 / 1e3);
    EXPECT_EQ(u::parse("120 GPa", dim::pressure), 120.0 * 1e9);
    EXPECT_EQ(u::parse("300 km/h", dim::velocity), 300.0 * 1000.0 / 3600.0);
    EXPECT_EQ(u::parse("5.3 m", dim::length), 5.3);
}

TEST(Units, ErrorMessagesSayWhatWasExpected) {
    EXPECT_EQ(error_of("22 kg", dim::force),
              "expected a force such as \"22 kN\" (units: N, kN, MN), got \"22 kg\", which is a mass");
    EXPECT_EQ(error_of("22", dim::force), "missing unit: expected a force such as \"22 kN\", got \"22\"");
    EXPECT_NE(error_of("300 m/s^2", dim::velocity).find("expected a speed such as \"300 km/h\""), std::string::npos);
    EXPECT_NE(error_of("5 kgs", dim::mass).find("unknown unit \"kgs\""), std::string::npos);
    EXPECT_NE(error_of("5 kgs", dim::mass).find("expected a mass such as \"15 kg\""), std::string::npos);
    EXPECT_NE(error_of("abc", dim::length).find("not a number"), std::string::npos);
    EXPECT_NE(error_of("", dim::length).find("empty value"), std::string::npos);
    EXPECT_NE(error_of("   ", dim::length).find("empty value"), std::string::npos);
    EXPECT_NE(error_of("1 N/m^1.5", dim::stiffness).find("which is a quantity in N/m^1.5"), std::string::npos);
    EXPECT_NE(error_of("1 N/m", dim::force / dim::length.pow(1.5)).find("such as \"1 N/m^1.5\""), std::string::npos);
    EXPECT_NE(error_of("10 rad/s", dim::frequency).find("which is an angular velocity"), std::string::npos);
}

TEST(Units, NonFiniteAndMalformedAreErrors) {
    for (const char* bad :
         {"nan", "nan m", "NaN m", "inf m", "-inf m", "infinity m", "1e999 m", "1e308 km", "-1e999 m", "1e-999 m",
          "5 m^", "5 m^x", "5 m^20", "5 m/", "5 m*", "5 /m", "5 m//s", "5 m/s/s", "5 (m)", "5 m,", "5 m 3", "5 m2",
          "5 kmin", "5 kdeg", "5 h h", "5 t", "5 M", "m", "5 5 m", "0x10 m", "5 m^-", "5 m⁻", "- 5 m", "--5 m",
          "5 °C", "5 m\x01", "5 m\n3"}) {
        try {
            u::parse(bad, dim::length);
            // a few of these are valid text but of the wrong dimension: still an error
            ADD_FAILURE() << "no error for \"" << bad << "\"";
        } catch (const std::invalid_argument& e) {
            const std::string msg = e.what();
            EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
            EXPECT_NE(msg.find("a length"), std::string::npos) << msg;
        }
    }
}

TEST(Units, ParseAny) {
    const u::Quantity q = u::parse_any("50 kN/m");
    EXPECT_TRUE(q.has_unit);
    EXPECT_EQ(q.dimension, dim::stiffness);
    EXPECT_EQ(q.value, 5e4);
    const u::Quantity p = u::parse_any("0.25");
    EXPECT_FALSE(p.has_unit);
    EXPECT_TRUE(p.dimension.is_dimensionless());
}

TEST(Units, DescribeNamesUnits) {
    EXPECT_EQ(u::describe(dim::force), "a force such as \"22 kN\" (units: N, kN, MN)");
    EXPECT_EQ(u::describe(dim::force / dim::length.pow(1.5)), "a quantity in N/m^1.5 such as \"1 N/m^1.5\"");
}

TEST(Units, FormatRoundTripsExactly) {
    struct C {
        double v;
        const char* unit;
        u::Dimension d;
    };
    const C cases[] = {
        {300.0 / 3.6, "km/h", dim::velocity},      {250.0 * 1000.0 / 3600.0, "km/h", dim::velocity},
        {22000.0, "kN", dim::force},               {1.8e7, "MN", dim::force},
        {1.5e-4, "mm^2", dim::area},               {150.0 / 1e6, "mm^2", dim::area},
        {-10.0 * std::numbers::pi / 180, "deg", dim::angle}, {0.1234567890123, "deg", dim::angle},
        {5e-4, "ms", dim::time},                   {0.12, "mm", dim::length},
        {1.0 / 3.0, "m", dim::length},             {0.0, "kN", dim::force},
        {1e-300, "kN", dim::force},                {1.7976931348623157e308, "N", dim::force},
        {2.2250738585072014e-308, "mm", dim::length}, {83.33333333333333, "km/h", dim::velocity},
    };
    for (const auto& c : cases) {
        const std::string s = u::format(c.v, c.unit);
        EXPECT_EQ(u::parse(s, c.d), c.v) << s;
    }
    EXPECT_EQ(u::format(300.0 * 1000.0 / 3600.0, "km/h"), "300 km/h");
    EXPECT_EQ(u::format(22000.0, "kN"), "22 kN");
    EXPECT_EQ(u::format(150.0 / 1e6, "mm^2"), "150 mm^2");
    EXPECT_EQ(u::format(0.12, "mm"), "120 mm");
    EXPECT_EQ(u::format(0.3, "1"), "0.3 1");
    EXPECT_THROW(u::format(1.0, "furlong"), std::invalid_argument);
}
