#include "core/units.hpp"
#include "core/text.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace railcosim::units {

using railcosim::quote;

namespace {

// ---------------------------------------------------------------- names of known dimensions

struct Named {
    Dimension d;
    const char* name;     // "a force"
    const char* example;  // "22 kN"
    const char* units;    // "N, kN, MN"
};

constexpr std::array<Named, 16> kNamed{{
    {dim::dimensionless, "a plain number", "0.3", "none, or %"},
    {dim::length, "a length", "5.3 m", "m, mm, cm, km"},
    {dim::mass, "a mass", "15 kg", "kg, g"},
    {dim::time, "a time", "0.5 ms", "s, ms, min, h"},
    {dim::angle, "an angle", "-10 deg", "deg, rad, mrad"},
    {dim::force, "a force", "22 kN", "N, kN, MN"},
    {dim::velocity, "a speed", "300 km/h", "km/h, m/s"},
    {dim::acceleration, "an acceleration", "9.81 m/s^2", "m/s^2"},
    {dim::frequency, "a frequency or rate", "20 Hz", "Hz, 1/s"},
    {dim::angular_velocity, "an angular velocity", "1 rad/s", "rad/s, deg/s"},
    {dim::mass_per_length, "a mass per length", "1.35 kg/m", "kg/m, g/m"},
    {dim::stiffness, "a stiffness", "50 kN/m", "N/m, kN/m, MN/m"},
    {dim::damping, "a damping coefficient", "100 N*s/m", "N*s/m, kN*s/m"},
    {dim::bending_stiffness, "a bending stiffness", "195 N*m^2", "N*m^2, kN*m^2"},
    {dim::area, "an area", "150 mm^2", "m^2, mm^2, cm^2"},
    {dim::pressure, "a pressure or modulus", "120 GPa", "Pa, kPa, MPa, GPa"},
}};

const Named* find_named(const Dimension& d) {
    for (const auto& n : kNamed)
        if (n.d == d) return &n;
    return nullptr;
}

std::string short_describe(const Dimension& d) {
    if (const Named* n = find_named(d)) return std::string(n->name) + " such as \"" + n->example + "\"";
    const std::string u = d.to_string();
    return "a quantity in " + u + " such as \"1 " + u + "\"";
}

std::string what_is(const Dimension& d) {
    if (const Named* n = find_named(d)) return n->name;
    return "a quantity in " + d.to_string();
}


// ---------------------------------------------------------------- exact scale arithmetic
//
// A unit's scale is kept as 10^exp10 · num / den so that SI-prefixed units convert with one
// correctly rounded multiplication or division ("150 mm^2" → 150 / 1e6).

struct Scale {
    double exp10 = 0;  // integer-valued unless a prefix carries a fractional exponent
    double num = 1, den = 1;
};

double pow10_exact(int e) {
    static constexpr std::array<double, 23> p{1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                              1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                              1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    if (e >= 0 && e < static_cast<int>(p.size())) return p[static_cast<std::size_t>(e)];
    return std::pow(10.0, e);
}

double apply(double value, const Scale& sc) {
    // Multiplications first, then divisions: "300 km/h" is 300 * 1000 / 3600.
    double v = value * sc.num;
    const double e = sc.exp10;
    const bool integral = e == std::floor(e) && std::fabs(e) < 400;
    if (integral && e > 0) v *= pow10_exact(static_cast<int>(e));
    if (!integral) v *= std::pow(10.0, e);
    v /= sc.den;
    if (integral && e < 0) v /= pow10_exact(static_cast<int>(-e));
    return v;
}

// ---------------------------------------------------------------- unit symbols

struct Base {
    std::string_view symbol;
    Dimension d;
    int exp10;            // scale = 10^exp10 * num / den
    double num, den;
    bool prefixable;
};

const std::array<Base, 12> kBase{{
    {"m", dim::length, 0, 1, 1, true},
    {"g", dim::mass, -3, 1, 1, true},
    {"s", dim::time, 0, 1, 1, true},
    {"N", dim::force, 0, 1, 1, true},
    {"Pa", dim::pressure, 0, 1, 1, true},
    {"Hz", dim::frequency, 0, 1, 1, true},
    {"rad", dim::angle, 0, 1, 1, true},
    {"min", dim::time, 0, 60, 1, false},
    {"h", dim::time, 0, 3600, 1, false},
    {"deg", dim::angle, 0, std::numbers::pi, 180, false},
    {"\xC2\xB0", dim::angle, 0, std::numbers::pi, 180, false},  // °
    {"%", dim::dimensionless, 0, 1, 100, false},
}};

struct Prefix {
    std::string_view symbol;
    int exp10;
};

constexpr std::array<Prefix, 9> kPrefix{{
    {"G", 9}, {"M", 6}, {"k", 3}, {"c", -2}, {"m", -3}, {"u", -6}, {"\xC2\xB5", -6} /* µ */,
    {"\xCE\xBC", -6} /* μ */, {"n", -9},
}};

const Base* find_base(std::string_view sym) {
    for (const auto& b : kBase)
        if (b.symbol == sym) return &b;
    return nullptr;
}

// Resolves "km", "kg", "mm", "GPa", "min" ... ; nullptr base when unknown.
const Base* resolve(std::string_view sym, int& prefix_exp10) {
    prefix_exp10 = 0;
    if (const Base* b = find_base(sym)) return b;
    for (const auto& p : kPrefix) {
        if (sym.size() > p.symbol.size() && sym.substr(0, p.symbol.size()) == p.symbol) {
            const Base* b = find_base(sym.substr(p.symbol.size()));
            if (b && b->prefixable) {
                prefix_exp10 = p.exp10;
                return b;
            }
        }
    }
    return nullptr;
}

// ---------------------------------------------------------------- the parser

class Parser {
public:
    explicit Parser(std::string_view text) : t_(text) {}

    Quantity run() {
        trim();
        if (t_.empty()) throw std::invalid_argument("empty value");
        Quantity q;
        const double number = parse_number();
        skip_ws();
        Scale sc;
        if (pos_ < t_.size()) {
            q.has_unit = true;
            parse_unit(q.dimension, sc);
        }
        q.value = apply(number, sc);
        if (!std::isfinite(q.value))
            throw std::invalid_argument("value out of range in " + quote(t_));
        return q;
    }

private:
    [[noreturn]] void fail(const std::string& what) const { throw std::invalid_argument(what + " in " + quote(t_)); }

    void trim() {
        auto ws = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
        while (!t_.empty() && ws(t_.front())) t_.remove_prefix(1);
        while (!t_.empty() && ws(t_.back())) t_.remove_suffix(1);
    }
    bool at_ws() const { return pos_ < t_.size() && (t_[pos_] == ' ' || t_[pos_] == '\t'); }
    bool skip_ws() {
        const std::size_t p0 = pos_;
        while (at_ws()) ++pos_;
        return pos_ != p0;
    }
    bool starts(std::string_view s) const { return t_.substr(pos_, s.size()) == s; }

    double parse_number() {
        bool neg = false;
        if (pos_ < t_.size() && (t_[pos_] == '+' || t_[pos_] == '-')) {
            neg = t_[pos_] == '-';
            ++pos_;
        }
        const char* first = t_.data() + pos_;
        const char* last = t_.data() + t_.size();
        if (first == last || !(std::isdigit(static_cast<unsigned char>(*first)) || *first == '.' ||
                               *first == 'n' || *first == 'N' || *first == 'i' || *first == 'I'))
            throw std::invalid_argument("not a number: " + quote(t_));
        double v = 0;
        const auto res = std::from_chars(first, last, v, std::chars_format::general);
        if (res.ec == std::errc::result_out_of_range)
            throw std::invalid_argument("number out of range in " + quote(t_));
        if (res.ec != std::errc())
            throw std::invalid_argument("not a number: " + quote(t_));
        if (!std::isfinite(v)) throw std::invalid_argument("not a finite number: " + quote(t_));
        pos_ = static_cast<std::size_t>(res.ptr - t_.data());
        return neg ? -v : v;
    }

    bool is_symbol_char() const {
        if (pos_ >= t_.size()) return false;
        const char c = t_[pos_];
        if (std::isalpha(static_cast<unsigned char>(c)) || c == '%') return true;
        return starts("\xC2\xB5") || starts("\xCE\xBC") || starts("\xC2\xB0");
    }
    void advance_symbol_char() { pos_ += (static_cast<unsigned char>(t_[pos_]) >= 0x80) ? 2 : 1; }

    bool at_mul() const { return starts("*") || starts("\xC2\xB7") || starts("\xE2\x8B\x85"); }
    void consume_mul() { pos_ += t_[pos_] == '*' ? 1 : (starts("\xC2\xB7") ? 2 : 3); }

    void parse_unit(Dimension& d, Scale& sc) {
        bool denominator = false;
        bool first = true;
        for (;;) {
            skip_ws();
            if (pos_ >= t_.size()) fail("unit missing after an operator");
            if (first && t_[pos_] == '1' && (pos_ + 1 == t_.size() || t_[pos_ + 1] == '/' || t_[pos_ + 1] == ' ')) {
                ++pos_;  // "1/s"
            } else {
                parse_term(d, sc, denominator ? -1.0 : 1.0);
            }
            first = false;
            const bool had_ws = skip_ws();
            if (pos_ >= t_.size()) return;
            if (at_mul()) {
                consume_mul();
            } else if (t_[pos_] == '/') {
                if (denominator) fail("more than one '/' (write \"kg/m*s\" for kg/(m*s))");
                denominator = true;
                ++pos_;
            } else if (had_ws && is_symbol_char()) {
                // "N m": a space multiplies
            } else {
                const auto lead = static_cast<unsigned char>(t_[pos_]);
                const std::size_t len = lead >= 0xF0 ? 4 : lead >= 0xE0 ? 3 : lead >= 0xC0 ? 2 : 1;
                fail("unexpected " + quote(t_.substr(pos_, len)));
            }
        }
    }

    void parse_term(Dimension& d, Scale& sc, double sign) {
        const std::size_t p0 = pos_;
        while (is_symbol_char()) advance_symbol_char();
        const std::string_view sym = t_.substr(p0, pos_ - p0);
        if (sym.empty()) {
            if (pos_ < t_.size() && (std::isdigit(static_cast<unsigned char>(t_[pos_])) || t_[pos_] == '.'))
                fail("unexpected number where a unit was expected");
            fail("unit expected");
        }
        int pexp = 0;
        const Base* b = resolve(sym, pexp);
        if (!b) throw std::invalid_argument("unknown unit " + quote(sym) + " in " + quote(t_));
        const double e = sign * parse_exponent();
        d = d * b->d.pow(e);
        sc.exp10 += (b->exp10 + pexp) * e;
        if (e == 1) {
            sc.num *= b->num;
            sc.den *= b->den;
        } else if (e == -1) {  // keep "km/h" as 1000 / 3600, not 1000 * (1/3600)
            sc.num *= b->den;
            sc.den *= b->num;
        } else {
            sc.num *= std::pow(b->num, e);
            sc.den *= std::pow(b->den, e);
        }
    }

    double parse_exponent() {
        if (pos_ < t_.size() && t_[pos_] == '^') {
            ++pos_;
            bool neg = false;
            if (pos_ < t_.size() && (t_[pos_] == '-' || t_[pos_] == '+')) {
                neg = t_[pos_] == '-';
                ++pos_;
            }
            const char* first = t_.data() + pos_;
            const char* last = t_.data() + t_.size();
            if (first == last || !(std::isdigit(static_cast<unsigned char>(*first)) || *first == '.'))
                fail("number expected after '^'");
            double e = 0;
            const auto res = std::from_chars(first, last, e, std::chars_format::fixed);
            if (res.ec != std::errc()) fail("bad exponent");
            pos_ = static_cast<std::size_t>(res.ptr - t_.data());
            if (e > 10) fail("exponent too large");
            return neg ? -e : e;
        }
        // Unicode superscripts: ⁻ ¹ ² ³ ⁰ ⁴..⁹
        bool neg = false, any = false;
        double e = 0;
        for (;;) {
            int digit = -1;
            if (starts("\xE2\x81\xBB")) {
                if (any || neg) fail("bad superscript exponent");
                neg = true;
                pos_ += 3;
                continue;
            } else if (starts("\xC2\xB9")) {
                digit = 1, pos_ += 2;
            } else if (starts("\xC2\xB2")) {
                digit = 2, pos_ += 2;
            } else if (starts("\xC2\xB3")) {
                digit = 3, pos_ += 2;
            } else if (starts("\xE2\x81\xB0")) {
                digit = 0, pos_ += 3;
            } else if (pos_ + 2 < t_.size() && starts("\xE2\x81") &&
                       static_cast<unsigned char>(t_[pos_ + 2]) >= 0xB4 &&
                       static_cast<unsigned char>(t_[pos_ + 2]) <= 0xB9) {
                digit = static_cast<unsigned char>(t_[pos_ + 2]) - 0xB0, pos_ += 3;
            } else {
                break;
            }
            any = true;
            e = e * 10 + digit;
            if (e > 10) fail("exponent too large");
        }
        if (neg && !any) fail("bad superscript exponent");
        if (!any) return 1.0;
        return neg ? -e : e;
    }

    std::string_view t_;
    std::size_t pos_ = 0;
};

std::string exponent_text(double e) {
    std::string s;
    if (std::fabs(e - 1.0) >= 1e-12) {
        s = "^";
        s += shortest(e);
    }
    return s;
}

}  // namespace

// ---------------------------------------------------------------- public API

std::string shortest(double v) {
    std::array<char, 64> buf{};
    const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
    return std::string(buf.data(), res.ptr);
}

std::string Dimension::to_string() const {
    // Express with N where there is mass and time (stiffness N/m, damping N*s/m), with kg where
    // there is mass but no time (kg, kg/m).
    struct Term {
        const char* sym;
        double e;
    };
    std::vector<Term> terms;
    auto near0 = [](double x) { return std::fabs(x) < 1e-9; };
    if (!near0(kg) && !near0(s)) {
        terms = {{"N", kg}, {"m", m - kg}, {"s", s + 2 * kg}, {"rad", rad}};
    } else {
        terms = {{"kg", kg}, {"m", m}, {"s", s}, {"rad", rad}};
    }
    std::string num, den;
    for (const auto& t : terms) {
        if (near0(t.e)) continue;
        std::string& out = t.e > 0 ? num : den;
        if (!out.empty()) out += "*";
        out += t.sym;
        out += exponent_text(std::fabs(t.e));
    }
    if (num.empty()) num.push_back('1');  // not num = "1": GCC 12 -Wrestrict false positive at -O3
    if (!den.empty()) {
        num += '/';
        num += den;
    }
    return num;
}

Quantity parse_any(std::string_view text) { return Parser(text).run(); }

std::string describe(const Dimension& d) {
    if (const Named* n = find_named(d))
        return std::string(n->name) + " such as \"" + n->example + "\" (units: " + n->units + ")";
    return short_describe(d);
}

double parse(std::string_view text, const Dimension& expected) {
    Quantity q;
    try {
        q = parse_any(text);
    } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(std::string(e.what()) + ": expected " + describe(expected));
    }
    if (!q.has_unit && !expected.is_dimensionless())
        throw std::invalid_argument("missing unit: expected " + short_describe(expected) + ", got " + quote(text));
    if (q.dimension != expected)
        throw std::invalid_argument("expected " + describe(expected) + ", got " + quote(text) + ", which is " +
                                    what_is(q.dimension));
    return q.value;
}

std::string format(double si_value, std::string_view unit) {
    const Quantity one = parse_any(std::string("1 ") + std::string(unit));
    const std::string u(unit);
    auto reads_back = [&](const std::string& s) {
        try {
            return parse_any(s).value == si_value;
        } catch (const std::invalid_argument&) {
            return false;
        }
    };
    if (std::isfinite(si_value)) {
        const double v = si_value / one.value;
        // Shortest text of v and of its neighbours; the first that reads back exactly wins.
        double cand[5] = {v, std::nextafter(v, INFINITY), std::nextafter(v, -INFINITY), 0, 0};
        cand[3] = std::nextafter(cand[1], INFINITY);
        cand[4] = std::nextafter(cand[2], -INFINITY);
        for (double c : cand) {
            const std::string s = shortest(c) + " " + u;
            if (reads_back(s)) return s;
        }
    }
    std::string out = shortest(si_value);
    if (!one.dimension.is_dimensionless()) {
        out += ' ';
        out += one.dimension.to_string();
    }
    return out;
}

}  // namespace railcosim::units
