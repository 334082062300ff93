// railcosim_corpus_asan: the malformed-case corpus under AddressSanitizer and
// UndefinedBehaviorSanitizer (built by cmake/Sanitizers.cmake, run as test SanitizedMalformedCorpus).
//
//   railcosim_corpus_asan DIR [--valid FILE]...
//
// Every *.yaml in DIR must be refused by parse_case with an InputError; every --valid FILE must be
// accepted. Then each file is also fed
//   * truncated after 0, 7, 14, ... bytes, and
//   * with random bytes flipped (std::mt19937, seed fixed per file name: deterministic),
// and each of those must give a Case or an InputError. Anything else (another exception, a
// sanitizer report) fails; the exit status is non-zero and the offending file is named.
//
// The top-level CMakeLists.txt globs tests/*/*.cpp into the gtest binary, which has its own main():
// this file is only compiled in when RAILCOSIM_CORPUS_ASAN_MAIN is defined (railcosim_corpus_asan).
#ifdef RAILCOSIM_CORPUS_ASAN_MAIN
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/case_loader.hpp"

namespace fs = std::filesystem;

namespace {

enum class Outcome { Accepted, Refused, Crashed };

struct Result {
    Outcome outcome;
    std::string what;
};

Result run(const std::string& text, const std::string& label) {
    try {
        const railcosim::Case c = railcosim::io::parse_case(text, label);
        return {Outcome::Accepted, c.name};
    } catch (const railcosim::InputError& e) {
        return {Outcome::Refused, e.what()};
    } catch (const std::exception& e) {
        return {Outcome::Crashed, std::string("unexpected exception: ") + e.what()};
    } catch (...) {
        return {Outcome::Crashed, "unexpected non-std exception"};
    }
}

bool read_file(const fs::path& path, std::string& out) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::ostringstream ss;
    ss << in.rdbuf();
    out = ss.str();
    return !in.bad();
}

// FNV-1a: a seed that depends only on the file name (std::hash is not stable across libraries).
std::uint32_t seed_of(const std::string& name) {
    std::uint32_t h = 2166136261u;
    for (unsigned char c : name) h = (h ^ c) * 16777619u;
    return h;
}

constexpr std::size_t kTruncateStep = 7;
constexpr int kFlipVariants = 24;   // mutants per file
constexpr int kMaxFlips = 8;        // bytes changed per mutant, 1..kMaxFlips

struct Totals {
    long variants = 0, accepted = 0, refused = 0;
    int failures = 0;
};

void fail(Totals& t, const std::string& file, const std::string& variant, const std::string& why) {
    std::fprintf(stderr, "FAIL %s [%s]: %s\n", file.c_str(), variant.c_str(), why.c_str());
    ++t.failures;
}

// Truncated and byte-flipped variants: a Case or an InputError, nothing else.
void mutate(const fs::path& path, const std::string& text, Totals& t) {
    const std::string label = path.string();
    auto check = [&](const std::string& variant, const std::string& v) {
        const Result r = run(v, label);
        ++t.variants;
        if (r.outcome == Outcome::Crashed) fail(t, label, variant, r.what);
        else if (r.outcome == Outcome::Accepted) ++t.accepted;
        else ++t.refused;
    };
    for (std::size_t n = 0; n < text.size(); n += kTruncateStep)
        check("truncated at " + std::to_string(n), text.substr(0, n));
    if (text.empty()) return;
    std::mt19937 gen(seed_of(path.filename().string()));
    for (int k = 0; k < kFlipVariants; ++k) {
        std::string v = text;
        const int flips = 1 + static_cast<int>(gen() % kMaxFlips);
        std::string where;
        for (int f = 0; f < flips; ++f) {
            const std::size_t pos = gen() % v.size();
            const auto mask = static_cast<unsigned char>(1 + gen() % 255);  // never 0: a real change
            v[pos] = static_cast<char>(static_cast<unsigned char>(v[pos]) ^ mask);
            where += (where.empty() ? "" : ",") + std::to_string(pos);
        }
        check("flipped bytes " + where, v);
    }
}

}  // namespace

int main(int argc, char** argv) {
    fs::path dir;
    std::vector<fs::path> valid;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--valid" && i + 1 < argc) valid.emplace_back(argv[++i]);
        else if (dir.empty() && a.rfind("--", 0) != 0) dir = a;
        else {
            std::fprintf(stderr, "usage: %s DIR [--valid FILE]...\n", argv[0]);
            return 2;
        }
    }
    if (dir.empty()) {
        std::fprintf(stderr, "usage: %s DIR [--valid FILE]...\n", argv[0]);
        return 2;
    }

    std::vector<fs::path> malformed;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.is_regular_file() && e.path().extension() == ".yaml") malformed.push_back(e.path());
    if (ec) {
        std::fprintf(stderr, "FAIL cannot list %s: %s\n", dir.string().c_str(), ec.message().c_str());
        return 1;
    }
    std::sort(malformed.begin(), malformed.end());
    if (malformed.empty()) {
        std::fprintf(stderr, "FAIL no *.yaml in %s\n", dir.string().c_str());
        return 1;
    }

    Totals t;
    auto check_file = [&](const fs::path& path, bool must_load) {
        std::string text;
        if (!read_file(path, text)) {
            fail(t, path.string(), "as is", "cannot read file");
            return;
        }
        const Result r = run(text, path.string());
        if (r.outcome == Outcome::Crashed) fail(t, path.string(), "as is", r.what);
        else if (must_load && r.outcome != Outcome::Accepted)
            fail(t, path.string(), "as is", "valid case refused: " + r.what);
        else if (!must_load && r.outcome != Outcome::Refused)
            fail(t, path.string(), "as is", "malformed case accepted (case \"" + r.what + "\")");
        mutate(path, text, t);
    };
    for (const auto& p : malformed) check_file(p, false);
    for (const auto& p : valid) check_file(p, true);

    std::printf("%zu malformed + %zu valid files, %ld variants (%ld accepted, %ld refused), %d failure(s)\n",
                malformed.size(), valid.size(), t.variants, t.accepted, t.refused, t.failures);
    return t.failures == 0 ? 0 : 1;
}

#endif  // RAILCOSIM_CORPUS_ASAN_MAIN
