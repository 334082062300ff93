#include "fem/modal_cache.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <vector>
#include <fmt/format.h>

namespace railcosim::fem {
namespace {

// Format 2 (2026-12-25): Φᵀ as the stepper holds it (each DOF's m modes contiguous), read straight
// into the basis, and a word-wise checksum. The key hashes kMagic too, so files of format 1
// ("RCSMODE1", until 2026-12-25) have other names: they are never found, never read (their reader,
// which migrated them, is gone: the method's version in the key made every format-1 file stale).
constexpr char kMagic[8] = {'R', 'C', 'S', 'M', 'O', 'D', 'E', '2'};
constexpr std::uint64_t kFnvOffset = 14695981039346656037ULL, kFnvPrime = 1099511628211ULL;

// FNV-1a 64, byte by byte: the model key (K and M, a few MB: its speed does not matter).
struct Fnv {
    std::uint64_t h = kFnvOffset;
    void add(const void* data, std::size_t bytes) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * kFnvPrime;
    }
    template <class T> void add(const T& x) { add(&x, sizeof(T)); }
};

// The file's checksum: four independent 64-bit lanes over 8-byte words, each lane
// acc ← rotl(acc + w·P2, 31)·P1 (the round of xxHash64, Collet), merged at the end with the length.
// Every step of a round is a bijection of acc for a given word and of the word for a given acc, so
// a change of any one word always changes its lane's final value (a flipped byte is always
// detected, not only with probability 1 − 2⁻⁶⁴); four lanes keep the multiplier pipelined: about a
// word per cycle, against a byte per ~4 cycles for FNV-1a. Chunks must be added in multiples of
// 32 bytes except the last (the file's pieces are: header 40 bytes, then whole arrays of doubles,
// so the header and ω are fed through a small staging buffer; see Checksum::add).
struct Checksum {
    static constexpr std::uint64_t P1 = 11400714785074694791ULL, P2 = 14029467366897019727ULL;
    std::uint64_t lane[4] = {P1 + P2, P2, 0, 0 - P1};
    std::uint64_t total = 0;
    unsigned char stage[32]{};
    std::size_t staged = 0;
    static std::uint64_t rotl(std::uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }
    static std::uint64_t round(std::uint64_t acc, std::uint64_t w) { return rotl(acc + w * P2, 31) * P1; }
    void block(const unsigned char* p) {
        std::uint64_t w[4];
        std::memcpy(w, p, 32);
        for (int i = 0; i < 4; ++i) lane[i] = round(lane[i], w[i]);
    }
    void add(const void* data, std::size_t bytes) {
        const auto* p = static_cast<const unsigned char*>(data);
        total += bytes;
        if (staged > 0) {  // complete the staged block first
            const std::size_t k = std::min(bytes, 32 - staged);
            std::memcpy(stage + staged, p, k);
            staged += k; p += k; bytes -= k;
            if (staged < 32) return;
            block(stage);
            staged = 0;
        }
        for (; bytes >= 32; p += 32, bytes -= 32) block(p);
        std::memcpy(stage, p, bytes);
        staged = bytes;
    }
    std::uint64_t value() const {
        std::uint64_t h = rotl(lane[0], 1) + rotl(lane[1], 7) + rotl(lane[2], 12) + rotl(lane[3], 18);
        for (int i = 0; i < 4; ++i) h = (h ^ round(0, lane[i])) * P1 + 9650029242287828579ULL;
        for (std::size_t i = 0; i < staged; ++i) h = rotl(h ^ (stage[i] * 2870177450012600261ULL), 11) * P1;
        h ^= total;
        h ^= h >> 33; h *= P2; h ^= h >> 29; h *= 1609587929392839161ULL; h ^= h >> 32;
        return h;
    }
};

void add_matrix(Fnv& f, const SparseMatrix& A) {
    const long rows = A.rows(), nnz = A.nonZeros();
    f.add(rows);
    f.add(nnz);
    f.add(A.outerIndexPtr(), sizeof(int) * static_cast<std::size_t>(A.outerSize() + 1));
    f.add(A.innerIndexPtr(), sizeof(int) * static_cast<std::size_t>(nnz));
    f.add(A.valuePtr(), sizeof(double) * static_cast<std::size_t>(nnz));
}

struct Header {
    char magic[8];
    std::uint64_t key;
    std::int64_t n, m;
    double cutoff_hz;
};

std::size_t expected_size(std::int64_t n, std::int64_t m) {
    return sizeof(Header) + sizeof(double) * static_cast<std::size_t>(m + n * m) + sizeof(std::uint64_t);
}

// The basis from `path`, or the reason it cannot be used.
std::string read(const std::string& path, std::uint64_t key, const FeSystem& sys, const ModalOptions& o, ModalBasis& b) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) return "unreadable";
    std::ifstream in(path, std::ios::binary);
    Header h{};
    if (size < sizeof(Header) || !in.read(reinterpret_cast<char*>(&h), sizeof h)) return "truncated header";
    if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0) return "not a mode cache file";
    if (h.key != key || h.n != sys.n || h.cutoff_hz != o.cutoff_hz) return "stale (another model or cut-off)";
    if (h.m < 0 || h.m >= h.n || size != expected_size(h.n, h.m)) return "wrong size";
    b.omega_rad_s.resize(h.m);
    b.phit.resize(h.m, h.n);
    Checksum f;
    f.add(&h, sizeof h);
    in.read(reinterpret_cast<char*>(b.omega_rad_s.data()), static_cast<std::streamsize>(sizeof(double) * static_cast<std::size_t>(h.m)));
    f.add(b.omega_rad_s.data(), sizeof(double) * static_cast<std::size_t>(h.m));
    // Φᵀ straight into the basis, in chunks of about 8 MB each hashed while it is in the cache.
    auto* p = reinterpret_cast<char*>(b.phit.data());
    const std::size_t all = sizeof(double) * static_cast<std::size_t>(h.n * h.m);
    constexpr std::size_t kChunk = std::size_t{1} << 23;
    for (std::size_t at = 0; at < all && in; at += kChunk) {
        const std::size_t bytes = std::min(kChunk, all - at);
        in.read(p + at, static_cast<std::streamsize>(bytes));
        f.add(p + at, bytes);
    }
    std::uint64_t stored = 0;
    in.read(reinterpret_cast<char*>(&stored), sizeof stored);
    if (!in) return "truncated";
    if (f.value() != stored) return "checksum mismatch (corrupted)";
    b.cutoff_hz = h.cutoff_hz;
    return "";
}

std::string write(const std::string& path, std::uint64_t key, const ModalBasis& b) {
    Header h{};
    std::memcpy(h.magic, kMagic, sizeof kMagic);
    h.key = key;
    h.n = b.phit.cols();
    h.m = b.count();
    h.cutoff_hz = b.cutoff_hz;
    Checksum f;
    f.add(&h, sizeof h);
    f.add(b.omega_rad_s.data(), sizeof(double) * static_cast<std::size_t>(h.m));
    const std::size_t all = sizeof(double) * static_cast<std::size_t>(h.n * h.m);
    f.add(b.phit.data(), all);
    const std::uint64_t sum = f.value();
    const std::string tmp = path + fmt::format(".tmp{}", static_cast<long>(::getpid()));
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(&h), sizeof h);
        out.write(reinterpret_cast<const char*>(b.omega_rad_s.data()), static_cast<std::streamsize>(sizeof(double) * static_cast<std::size_t>(h.m)));
        out.write(reinterpret_cast<const char*>(b.phit.data()), static_cast<std::streamsize>(all));  // Φᵀ, DOF after DOF
        out.write(reinterpret_cast<const char*>(&sum), sizeof sum);
        if (!out) return "could not write " + tmp;
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) return "could not rename " + tmp + ": " + ec.message();
    return "";
}

std::uint64_t key_for(const char (&magic)[8], const FeSystem& sys, const ModalOptions& o) {
    Fnv f;
    f.add(magic, sizeof magic);
    add_matrix(f, sys.K);
    add_matrix(f, sys.M);
    f.add(o.cutoff_hz);
    f.add(o.tolerance);
    f.add(o.window_modes);  // the windows change the modes' last bits: a run is the same with or without the cache
    f.add(kModesMethodVersion);  // so does the method (fem/modal.hpp): a file of another method is never found
    f.add(o.spectra_restarted);
    f.add(o.block_size);
    f.add(o.full_reorthogonalisation);
    return f.h;
}

}  // namespace

std::string default_mode_cache_dir() {
    if (const char* d = std::getenv("RAILCOSIM_MODE_CACHE")) return d;
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/railcosim/modes";
    if (const char* home = std::getenv("HOME"); home && *home) return std::string(home) + "/.cache/railcosim/modes";
    return "";
}

std::uint64_t mode_cache_key(const FeSystem& sys, const ModalOptions& o) { return key_for(kMagic, sys, o); }

CachedModes cached_modes(const FeSystem& sys, const ModalOptions& o, const std::string& dir) {
    CachedModes r;
    if (dir.empty()) {
        r.basis = compute_modes(sys, o);
        return r;
    }
    const std::uint64_t key = mode_cache_key(sys, o);
    r.path = fmt::format("{}/modes-{:016x}.bin", dir, key);
    if (std::filesystem::exists(r.path)) {
        r.rejected = read(r.path, key, sys, o, r.basis);
        if (r.rejected.empty()) {
            r.from_cache = true;
            return r;
        }
    }
    r.basis = compute_modes(sys, o);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    const std::string w = write(r.path, key, r.basis);
    if (!w.empty()) r.rejected += (r.rejected.empty() ? "" : "; ") + w;
    return r;
}

double cached_highest_hz(const FeSystem& sys, const ModalOptions& o, const std::string& dir) {
    if (dir.empty()) return -1.0;
    const std::uint64_t key = mode_cache_key(sys, o);
    const std::string path = fmt::format("{}/modes-{:016x}.bin", dir, key);
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) return -1.0;
    std::ifstream in(path, std::ios::binary);
    Header h{};
    if (!in.read(reinterpret_cast<char*>(&h), sizeof h) || std::memcmp(h.magic, kMagic, sizeof kMagic) != 0 || h.key != key ||
        h.n != sys.n || h.m <= 0 || h.m >= h.n || size != expected_size(h.n, h.m))
        return -1.0;
    in.seekg(static_cast<std::streamoff>(sizeof h + sizeof(double) * static_cast<std::size_t>(h.m - 1)));
    double w = 0.0;
    if (!in.read(reinterpret_cast<char*>(&w), sizeof w)) return -1.0;
    return w / (2.0 * 3.14159265358979323846);
}

}  // namespace railcosim::fem
