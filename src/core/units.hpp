// Unit-carrying quantities of the case file ("300 km/h", "22 kN", "195 N*m^2").
//
// A Dimension is a vector of exponents over (kg, m, s, rad). The radian is kept as its own
// dimension so an angle ("-10 deg") is never mistaken for a plain number or a rate ("rad/s" is
// not "Hz"); "Hz" and "1/s" are the same dimension. Exponents may be fractional ("N/m^1.5").
//
// Grammar of a quantity (whitespace around the number and the operators is free):
//   quantity := number [unit]
//   number   := [+-] decimal floating point ("5", "-0.2", "1e-4"); nan / inf / out of range are errors
//   unit     := ["1"] ( "/" term... | term ( ("*" | "·" | "⋅" | " ") term )* [ "/" term ( ("*" | "·" | " ") term )* ] )
//   term     := symbol [ "^" [-+]exponent | superscript ("²", "³", "⁻¹", ...) ]
//   symbol   := [prefix] m | g | s | N | Pa | Hz | rad     prefix: G M k c m u µ μ n
//             | min | h | deg | ° | %                         (no prefix)
// At most one "/": everything after it is in the denominator ("kg/m*s" is kg/(m·s)).
// "km/h" is km / h. A plain number is accepted only where a dimensionless value is expected,
// and "%" means 0.01 ("30 %").
//
// Values come back in SI (kg, m, s, N, Pa, rad).
#pragma once

#include <string>
#include <string_view>

namespace railcosim::units {

struct Dimension {
    double kg = 0, m = 0, s = 0, rad = 0;

    constexpr Dimension operator*(const Dimension& o) const { return {kg + o.kg, m + o.m, s + o.s, rad + o.rad}; }
    constexpr Dimension operator/(const Dimension& o) const { return {kg - o.kg, m - o.m, s - o.s, rad - o.rad}; }
    constexpr Dimension pow(double e) const { return {kg * e, m * e, s * e, rad * e}; }
    // Exponents compare with a 1e-9 tolerance (fractional exponents come from parsed text).
    constexpr bool operator==(const Dimension& o) const {
        return close(kg, o.kg) && close(m, o.m) && close(s, o.s) && close(rad, o.rad);
    }
    constexpr bool operator!=(const Dimension& o) const { return !(*this == o); }
    constexpr bool is_dimensionless() const { return *this == Dimension{}; }

    // Best-effort SI unit text in ASCII, parseable by parse(): "N/m", "N*s/m", "N*m^2", "kg/m",
    // "m/s", "1/s", "N/m^1.5", "rad"; "1" for dimensionless.
    std::string to_string() const;

private:
    static constexpr bool close(double a, double b) { return (a - b) < 1e-9 && (b - a) < 1e-9; }
};

namespace dim {
inline constexpr Dimension dimensionless{};
inline constexpr Dimension mass{1, 0, 0, 0};
inline constexpr Dimension length{0, 1, 0, 0};
inline constexpr Dimension time{0, 0, 1, 0};
inline constexpr Dimension angle{0, 0, 0, 1};
inline constexpr Dimension force{1, 1, -2, 0};              // N
inline constexpr Dimension velocity{0, 1, -1, 0};           // m/s
inline constexpr Dimension acceleration{0, 1, -2, 0};       // m/s²
inline constexpr Dimension frequency{0, 0, -1, 0};          // Hz
inline constexpr Dimension inverse_time{0, 0, -1, 0};       // 1/s, same as frequency
inline constexpr Dimension angular_velocity{0, 0, -1, 1};   // rad/s
inline constexpr Dimension mass_per_length{1, -1, 0, 0};    // kg/m
inline constexpr Dimension stiffness{1, 0, -2, 0};          // N/m
inline constexpr Dimension damping{1, 0, -1, 0};            // N·s/m
inline constexpr Dimension bending_stiffness{1, 3, -2, 0};  // N·m²
inline constexpr Dimension area{0, 2, 0, 0};                // m²
inline constexpr Dimension pressure{1, -1, -2, 0};          // Pa
}  // namespace dim

// A parsed quantity before any dimension check.
struct Quantity {
    double value = 0.0;     // SI
    Dimension dimension;
    bool has_unit = false;  // false for a plain number
};

// Parses a quantity of any dimension. Throws std::invalid_argument on malformed text, an unknown
// unit or a non-finite value (the message says what is wrong, not what was expected).
Quantity parse_any(std::string_view text);

// Parses a quantity and checks its dimension; returns the SI value. Throws std::invalid_argument
// with a message saying what was expected, e.g.
//   expected a force such as "22 kN" (units: N, kN, MN), got "22 kg", which is a mass
//   missing unit: expected a force such as "22 kN", got "22"
double parse(std::string_view text, const Dimension& expected);

// "a force such as \"22 kN\" (units: N, kN, MN)"; for dimensions without a name
// "a quantity in N/m^1.5 such as \"1 N/m^1.5\"".
std::string describe(const Dimension& d);

// Text of an SI value in the given unit (e.g. format(83.33, "km/h") == "300 km/h") that parse()
// turns back into exactly the same double. Uses the shortest decimal that round-trips; falls
// back to the SI unit of the dimension when no decimal in `unit` round-trips exactly.
// Throws std::invalid_argument if `unit` is not a valid unit.
std::string format(double si_value, std::string_view unit);

// Shortest decimal text of a double that reads back exactly ("0.1", "1e-09", "20000").
std::string shortest(double v);

}  // namespace railcosim::units
