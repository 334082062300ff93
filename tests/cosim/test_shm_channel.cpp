// Shared-memory channel (src/cosim/shm_channel.hpp, docs/cosim-shm.md): two real processes via
// fork(). Children never return into gtest: they run a small body and leave with _exit(); the exit
// code says whether their checks held. Timings are printed, never asserted (except the 5 s bound on
// noticing a dead peer, which is a requirement with a wide margin).
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <functional>
#include <string>
#include <vector>

#include "cosim/interface.hpp"
#include "cosim/shm_channel.hpp"
#include "railcosim/cosim_shm.h"

using namespace railcosim::cosim;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Runs body in a forked child; the child leaves with _exit(body()) (or 100 on an exception).
pid_t fork_child(const std::function<int()>& body) {
    std::fflush(stdout);
    std::fflush(stderr);
    pid_t pid = fork();
    if (pid == 0) {
        int rc = 100;
        try {
            rc = body();
        } catch (const std::exception& e) {
            std::fprintf(stderr, "[child %d] %s\n", static_cast<int>(getpid()), e.what());
        } catch (...) {
        }
        _exit(rc);
    }
    return pid;
}

int wait_exit(pid_t pid) {
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : 1000 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

bool segment_exists(const std::string& name) {
    struct stat st{};
    return stat(("/dev/shm" + name).c_str(), &st) == 0;
}

// Segments in /dev/shm made by the given creator pid.
std::vector<std::string> leftovers(pid_t creator) {
    std::vector<std::string> out;
    const std::string prefix = "railcosim-" + std::to_string(creator) + "-";
    if (DIR* d = opendir("/dev/shm")) {
        while (dirent* e = readdir(d))
            if (std::strncmp(e->d_name, prefix.c_str(), prefix.size()) == 0) out.emplace_back(e->d_name);
        closedir(d);
    }
    return out;
}

// Reads up to n bytes from fd, waiting at most timeout_s; returns the count (0 on timeout/EOF).
std::size_t read_with_timeout(int fd, void* buf, std::size_t n, double timeout_s) {
    std::size_t got = 0;
    const auto t0 = Clock::now();
    while (got < n) {
        const double left = timeout_s - seconds_since(t0);
        if (left <= 0) break;
        pollfd p{fd, POLLIN, 0};
        if (poll(&p, 1, static_cast<int>(left * 1000) + 1) <= 0) break;
        ssize_t r = read(fd, static_cast<char*>(buf) + got, n - got);
        if (r <= 0) break;
        got += static_cast<std::size_t>(r);
    }
    return got;
}

// Blocks until the other end of the pipe is closed (a child parked while the parent tests).
void park_on(int fd) {
    char c;
    while (read(fd, &c, 1) > 0) {
    }
}

constexpr std::uint32_t kItems = 2;

struct FeToMb {  // railcosim's FE→MB payload: command word + one ContactLoad per pantograph
    rcosim_payload_head head;
    ContactLoad load[kItems];
};
struct MbToFe {  // MB→FE: command word + one StripKinematics per pantograph
    rcosim_payload_head head;
    StripKinematics kin[kItems];
};
static_assert(sizeof(FeToMb) == payload_bytes_fe_to_mb(kItems));
static_assert(sizeof(MbToFe) == payload_bytes_mb_to_fe(kItems));

// Record i of the FE side: awkward doubles (negative zero, subnormals, large, irrational).
FeToMb make_fe_record(int i) {
    FeToMb r;
    std::memset(static_cast<void*>(&r), 0, sizeof r);
    r.head = {RCOSIM_CMD_STEP, kItems};
    for (std::uint32_t k = 0; k < kItems; ++k) {
        ContactLoad& c = r.load[k];
        c.time_s = i * 1e-3;
        c.force_W[0] = std::sqrt(2.0 + i) * (k + 1);
        c.force_W[1] = (i % 7 == 0) ? -0.0 : -1.0 / (i + 3.0);
        c.force_W[2] = 120.0 + std::sin(0.01 * i) + 5e-324 * (i % 3);  // subnormal bits
        c.point_W[0] = 1e300 / (i + 1.0);
        c.point_W[1] = std::nextafter(static_cast<double>(i), 1e9);
        c.point_W[2] = 5.3 + k;
        c.in_contact = (i + static_cast<int>(k)) % 3;
    }
    return r;
}

// What the MB side answers to a record (any deterministic function of every byte).
MbToFe transform(const FeToMb& in) {
    MbToFe r;
    std::memset(static_cast<void*>(&r), 0, sizeof r);
    r.head = {RCOSIM_CMD_STEP, kItems};
    for (std::uint32_t k = 0; k < kItems; ++k) {
        const ContactLoad& c = in.load[k];
        StripKinematics& s = r.kin[k];
        s.time_s = c.time_s;
        for (int j = 0; j < 3; ++j) {
            s.p_a_W[j] = c.force_W[j] * 3.0 - c.point_W[j];
            s.p_b_W[j] = c.point_W[j] / 7.0;
            s.v_a_W[j] = -c.force_W[j];
            s.v_b_W[j] = c.point_W[j] + c.in_contact;
            s.n_W[j] = c.force_W[j] * c.point_W[j];
        }
    }
    return r;
}

// MB side of a simple run: open, answer transform() to every record until the finish command.
int echo_peer(const std::string& name, int limit) {
    ShmChannel ch = ShmChannel::open(name, kItems, sizeof(FeToMb), sizeof(MbToFe));
    FeToMb in;
    for (int i = 0; i < limit; ++i) {
        const double t = ch.receive(&in);
        if (in.head.command == RCOSIM_CMD_FINISH) break;
        MbToFe out = transform(in);
        ch.send(&out, t);
    }
    ch.mark_finished();
    return 0;
}

}  // namespace

// ---- records between two processes -----------------------------------------------------------------

TEST(ShmChannel, RoundTripTenThousandRecordsBitForBit) {
    constexpr int N = 10000;
    ShmChannel fe = ShmChannel::create(kItems, sizeof(FeToMb), sizeof(MbToFe));
    const std::string name = fe.name();
    ASSERT_TRUE(is_valid_shm_name(name)) << name;
    ASSERT_TRUE(segment_exists(name));
    const pid_t child = fork_child([&] { return echo_peer(name, N + 1); });
    fe.expect_peer(child);
    fe.wait_attached();
    EXPECT_FALSE(segment_exists(name)) << "the name must be gone once the peer has attached";
    EXPECT_EQ(fe.peer_pid(), child);

    const rcosim_shm_header* h = fe.header();
    const auto* in_rec = reinterpret_cast<const rcosim_shm_record*>(reinterpret_cast<const char*>(h) +
                                                                    h->record_offset[RCOSIM_DIR_MB_TO_FE]);
    int mismatches = 0, bad_seq = 0, bad_time = 0;
    std::vector<double> rtt_us;
    rtt_us.reserve(N);
    MbToFe back;
    const auto t_all = Clock::now();
    for (int i = 0; i < N; ++i) {
        const FeToMb out = make_fe_record(i);
        const double t = i * 1e-3 + 1e-17 * i;
        const auto t0 = Clock::now();
        fe.send(&out, t);
        const double t_back = fe.receive(&back);
        rtt_us.push_back(seconds_since(t0) * 1e6);
        const MbToFe expected = transform(out);
        if (std::memcmp(&back, &expected, sizeof back) != 0) ++mismatches;
        if (std::memcmp(&t_back, &t, sizeof t) != 0) ++bad_time;
        if (in_rec->sequence != static_cast<std::uint64_t>(i + 1)) ++bad_seq;
    }
    const double total_s = seconds_since(t_all);
    FeToMb finish = make_fe_record(N);
    finish.head.command = RCOSIM_CMD_FINISH;
    fe.send(&finish, N * 1e-3);
    fe.mark_finished();
    EXPECT_EQ(wait_exit(child), 0);
    EXPECT_EQ(mismatches, 0);
    EXPECT_EQ(bad_time, 0);
    EXPECT_EQ(bad_seq, 0);
    EXPECT_EQ(fe.sent(), static_cast<std::uint64_t>(N + 1));
    EXPECT_EQ(fe.received(), static_cast<std::uint64_t>(N));

    std::sort(rtt_us.begin(), rtt_us.end());
    std::printf("[ShmLatency] back-to-back round trip (send + receive, %zu + %zu bytes), %d records: mean %.2f us, "
                "median %.2f us, p99 %.2f us, max %.1f us\n",
                sizeof(FeToMb), sizeof(MbToFe), N, total_s / N * 1e6, rtt_us[N / 2], rtt_us[N * 99 / 100],
                rtt_us.back());
    EXPECT_TRUE(leftovers(getpid()).empty());
}

// Each side computes for a while between exchanges, as in a run (~0.3 ms per side per step): the
// per-step overhead over the pure work is what a run pays for the two processes.
// Printed for the default (adaptive) spin and for a plain 50 us spin followed by the futex.
TEST(ShmChannel, LatencyWithComputeBetweenStepsIsPrinted) {
    constexpr int N = 200;
    constexpr double work_s = 300e-6;
    auto busy = [](double s) {
        const auto t0 = Clock::now();
        volatile double x = 0;
        while (seconds_since(t0) < s) x = x + 1.0;
    };
    struct Setting {
        const char* label;
        double spin_s, adaptive_max_s;
    };
    for (const Setting& set : {Setting{"default (50 us + adaptive up to 1 ms)", ShmOptions{}.spin_s, ShmOptions{}.adaptive_spin_max_s},
                               Setting{"fixed 50 us spin, then futex", 50e-6, 0.0}}) {
        ShmOptions opt;
        opt.spin_s = set.spin_s;
        opt.adaptive_spin_max_s = set.adaptive_max_s;
        ShmChannel fe = ShmChannel::create(1, 64, 64, opt);
        const std::string name = fe.name();
        const pid_t child = fork_child([&] {
            ShmChannel mb = ShmChannel::open(name, 1, 64, 64, opt);
            char buf[64];
            for (int i = 0; i < N; ++i) {
                const double t = mb.receive(buf);
                busy(work_s);
                mb.send(buf, t);
            }
            mb.mark_finished();
            return 0;
        });
        fe.wait_attached();
        char buf[64] = {};
        const auto t0 = Clock::now();
        for (int i = 0; i < N; ++i) {
            busy(work_s);
            fe.send(buf, i);
            fe.receive(buf);
        }
        const double total = seconds_since(t0);
        EXPECT_EQ(wait_exit(child), 0);
        const double overhead_us = (total / N - 2 * work_s) * 1e6;
        std::printf("[ShmLatency] spin %s, %.0f us of work per side and step: %.1f us per step, exchange "
                    "overhead %.1f us per step (two hand-overs, %.1f%% of the work)\n",
                    set.label, work_s * 1e6, total / N * 1e6, overhead_us, 100.0 * overhead_us / (2 * work_s * 1e6));
    }
}

TEST(ShmChannel, TwoChannelsAtOnceDoNotInterfere) {
    constexpr int N = 2000;
    ShmChannel a = ShmChannel::create(1, sizeof(double), 2 * sizeof(double));
    ShmChannel b = ShmChannel::create(3, 3 * sizeof(double), sizeof(double));
    ASSERT_NE(a.name(), b.name());
    const std::string na = a.name(), nb = b.name();
    const pid_t child = fork_child([&] {
        ShmChannel pa = ShmChannel::open(na, 1, sizeof(double), 2 * sizeof(double));
        ShmChannel pb = ShmChannel::open(nb, 3, 3 * sizeof(double), sizeof(double));
        for (int i = 0; i < N; ++i) {
            double x, y[3];
            const double ta = pa.receive(&x);
            const double tb = pb.receive(y);
            const double ra[2] = {x + 1.0, ta};
            const double rb = y[0] + y[1] + y[2];
            pb.send(&rb, tb);  // answer in the other order than received
            pa.send(ra, ta);
        }
        pa.mark_finished();
        pb.mark_finished();
        return 0;
    });
    a.wait_attached();
    b.wait_attached();
    int bad = 0;
    for (int i = 0; i < N; ++i) {
        const double x = i * 0.5, y[3] = {1.0 * i, -2.0, 0.25 * i};
        a.send(&x, 10.0 + i);
        b.send(y, 20.0 + i);
        double ra[2], rb;
        const double ta = a.receive(ra);
        const double tb = b.receive(&rb);
        if (ra[0] != x + 1.0 || ra[1] != 10.0 + i || ta != 10.0 + i) ++bad;
        if (rb != y[0] + y[1] + y[2] || tb != 20.0 + i) ++bad;
    }
    EXPECT_EQ(bad, 0);
    EXPECT_EQ(wait_exit(child), 0);
    EXPECT_TRUE(leftovers(getpid()).empty());
}

// ---- layout checks -------------------------------------------------------------------------------------

namespace {
std::string open_error(const std::string& name, std::uint32_t items, std::size_t fe, std::size_t mb) {
    try {
        ShmChannel::open(name, items, fe, mb);
    } catch (const ShmError& e) {
        return e.what();
    }
    return "(opened)";
}
}  // namespace

TEST(ShmChannel, LayoutMismatchIsRefusedNamingTheField) {
    ShmChannel fe = ShmChannel::create(2, 136, 264);
    const std::string name = fe.name();
    rcosim_shm_header* h = fe.header();

    std::string e = open_error(name, 2, 144, 264);
    EXPECT_NE(e.find("payload_bytes[FE→MB]"), std::string::npos) << e;
    EXPECT_NE(e.find("region has 136, this side expects 144"), std::string::npos) << e;

    e = open_error(name, 2, 136, 256);
    EXPECT_NE(e.find("payload_bytes[MB→FE]"), std::string::npos) << e;
    EXPECT_NE(e.find("264"), std::string::npos) << e;

    e = open_error(name, 3, 136, 264);
    EXPECT_NE(e.find("'items' differs: the region has 2, this side expects 3"), std::string::npos) << e;

    h->magic[0] = 'X';
    e = open_error(name, 2, 136, 264);
    EXPECT_NE(e.find("'magic'"), std::string::npos) << e;
    EXPECT_NE(e.find("58 43 4f"), std::string::npos) << e;  // what the region has
    h->magic[0] = 'R';

    h->layout_version = 2;
    e = open_error(name, 2, 136, 264);
    EXPECT_NE(e.find("'layout_version' differs: the region has 2, this side expects 1"), std::string::npos) << e;
    h->layout_version = RCOSIM_SHM_LAYOUT_VERSION;

    h->header_bytes = 512;
    e = open_error(name, 2, 136, 264);
    EXPECT_NE(e.find("'header_bytes' differs: the region has 512, this side expects 640"), std::string::npos) << e;
    h->header_bytes = RCOSIM_SHM_HEADER_BYTES;

    const std::uint64_t size = h->region_bytes;
    h->region_bytes = size + 64;  // the header claims more than the segment holds
    e = open_error(name, 2, 136, 264);
    EXPECT_NE(e.find("region_bytes"), std::string::npos) << e;
    EXPECT_NE(e.find(std::to_string(size + 64)), std::string::npos) << e;
    h->region_bytes = size;

    h->record_offset[1] += 64;
    e = open_error(name, 2, 136, 264);
    EXPECT_NE(e.find("record_offset[MB→FE]"), std::string::npos) << e;
    h->record_offset[1] -= 64;

    // Refused opens neither attached nor removed anything; the right expectations now attach.
    EXPECT_EQ(h->attached, RCOSIM_ATTACH_WAITING);
    EXPECT_TRUE(segment_exists(name));
    EXPECT_EQ(open_error(name, 2, 136, 264), "(opened)");
    EXPECT_FALSE(segment_exists(name));
}

TEST(ShmChannel, BadNamesAreRefused) {
    for (const char* bad : {"", "/", "railcosim-1-0123456789abcdef0123456789abcdef", "/railcosim--0123456789abcdef0123456789abcdef",
                            "/railcosim-12-0123456789ABCDEF0123456789ABCDEF", "/railcosim-12-0123456789abcdef",
                            "/railcosim-12-0123456789abcdef0123456789abcdef0", "/railcosim-12-../../../etc/passwd",
                            "/other-12-0123456789abcdef0123456789abcdef", "/railcosim-12345678901-0123456789abcdef0123456789abcdef"}) {
        EXPECT_FALSE(is_valid_shm_name(bad)) << bad;
        try {
            ShmChannel::open(bad, 1, 8, 8);
            ADD_FAILURE() << "opened " << bad;
        } catch (const ShmError& e) {
            EXPECT_EQ(e.kind(), ShmError::Kind::bad_name) << e.what();
            EXPECT_NE(std::string(e.what()).find("/railcosim-<pid>-<32 lowercase hex digits>"), std::string::npos);
        }
    }
    EXPECT_TRUE(is_valid_shm_name("/railcosim-12-0123456789abcdef0123456789abcdef"));
    const std::string missing = "/railcosim-12-0123456789abcdef0123456789abcdef";
    const std::string e = open_error(missing, 1, 8, 8);
    EXPECT_NE(e.find("no such segment"), std::string::npos) << e;
}

// ---- permissions and clean-up ---------------------------------------------------------------------------

TEST(ShmChannel, SegmentIsOwnerOnlyAndGoneAfterAttachAndClose) {
    std::string name;
    {
        ShmChannel fe = ShmChannel::create(1, 8, 8);
        name = fe.name();
        struct stat st{};
        ASSERT_EQ(stat(("/dev/shm" + name).c_str(), &st), 0);
        EXPECT_EQ(st.st_mode & 07777, 0600u);
        EXPECT_EQ(st.st_uid, geteuid());
        {
            ShmChannel mb = ShmChannel::open(name, 1, 8, 8);
            EXPECT_FALSE(segment_exists(name)) << "the peer removes the name when it attaches";
            fe.wait_attached();
            EXPECT_FALSE(segment_exists(name));
            // A second peer cannot attach: the name is gone.
            EXPECT_NE(open_error(name, 1, 8, 8).find("no such segment"), std::string::npos);
            double x = 4.5, y = 0;
            fe.send(&x, 1.0);
            EXPECT_EQ(mb.receive(&y), 1.0);
            EXPECT_EQ(y, 4.5);
        }
        // The MB side closed without finishing: the FE side hears of it at its next wait.
        double y = 0;
        try {
            fe.receive(&y);
            ADD_FAILURE() << "receive after the peer closed";
        } catch (const ShmError& e) {
            EXPECT_EQ(e.kind(), ShmError::Kind::peer_failed) << e.what();
            EXPECT_NE(std::string(e.what()).find("closed the channel without finishing"), std::string::npos);
        }
    }
    EXPECT_FALSE(segment_exists(name));

    {  // a creator that never sees a peer removes its name in its destructor
        ShmChannel fe = ShmChannel::create(1, 8, 8);
        name = fe.name();
        EXPECT_TRUE(segment_exists(name));
    }
    EXPECT_FALSE(segment_exists(name));
    EXPECT_TRUE(leftovers(getpid()).empty());
}

TEST(ShmChannel, SegmentOpenToOthersIsRefused) {
    const std::string name = "/railcosim-" + std::to_string(getpid()) + "-00000000000000000000000000000abc";
    int fd = shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(fchmod(fd, 0644), 0);
    ASSERT_EQ(ftruncate(fd, 4096), 0);
    close(fd);
    const std::string e = open_error(name, 1, 8, 8);
    shm_unlink(name.c_str());
    EXPECT_NE(e.find("mode 0644"), std::string::npos) << e;
    EXPECT_NE(e.find("0600"), std::string::npos) << e;
}

TEST(ShmChannel, StaleSegmentOfADeadCreatorIsSwept) {
    const pid_t dead = fork_child([] { return 0; });
    ASSERT_EQ(wait_exit(dead), 0);
    const std::string stale = "/railcosim-" + std::to_string(dead) + "-0123456789abcdef0123456789abcdef";
    int fd = shm_open(stale.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
    ASSERT_GE(fd, 0);
    close(fd);
    ShmChannel live = ShmChannel::create(1, 8, 8);  // a live creator's segment stays
    EXPECT_GE(remove_stale_segments(), 1u);
    EXPECT_FALSE(segment_exists(stale));
    EXPECT_TRUE(segment_exists(live.name()));
}

TEST(ShmChannel, AttachTimeoutRemovesTheSegment) {
    ShmOptions opt;
    opt.attach_timeout_s = 0.3;
    ShmChannel fe = ShmChannel::create(1, 8, 8, opt);
    const std::string name = fe.name();
    const auto t0 = Clock::now();
    try {
        fe.wait_attached();
        ADD_FAILURE() << "attached without a peer";
    } catch (const ShmError& e) {
        EXPECT_EQ(e.kind(), ShmError::Kind::timeout) << e.what();
        EXPECT_NE(std::string(e.what()).find("the MB side to attach"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("segment was removed"), std::string::npos) << e.what();
    }
    EXPECT_LT(seconds_since(t0), 2.0);
    EXPECT_FALSE(segment_exists(name));
}

TEST(ShmChannel, ChildThatDiesBeforeAttachingIsNoticed) {
    ShmChannel fe = ShmChannel::create(1, 8, 8);  // default 30 s attach timeout
    const std::string name = fe.name();
    const pid_t child = fork_child([] { return 7; });
    fe.expect_peer(child);
    const auto t0 = Clock::now();
    try {
        fe.wait_attached();
        ADD_FAILURE() << "attached";
    } catch (const ShmError& e) {
        EXPECT_EQ(e.kind(), ShmError::Kind::peer_died) << e.what();
        EXPECT_NE(std::string(e.what()).find("pid " + std::to_string(child)), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("exited with status 7"), std::string::npos) << e.what();
    }
    EXPECT_LT(seconds_since(t0), 5.0);
    EXPECT_EQ(wait_exit(child), 7);  // not reaped by the liveness check
    EXPECT_FALSE(segment_exists(name));
}

// ---- peer death, failure, finish, silence ----------------------------------------------------------------

TEST(ShmChannel, KilledPeerIsReportedWithPidAndSignal) {
    ShmChannel fe = ShmChannel::create(kItems, sizeof(FeToMb), sizeof(MbToFe));
    const std::string name = fe.name();
    const pid_t child = fork_child([&] { return echo_peer(name, 1 << 30); });
    // No expect_peer(): the pid comes from the header, the default strategy sees it is our child.
    MbToFe back;
    for (int i = 0; i < 100; ++i) {
        const FeToMb out = make_fe_record(i);
        fe.send(&out, i);
        fe.receive(&back);
    }
    EXPECT_EQ(fe.peer_pid(), child);
    ASSERT_EQ(kill(child, SIGKILL), 0);
    const auto t0 = Clock::now();
    std::string msg;
    try {
        const FeToMb out = make_fe_record(100);
        fe.send(&out, 100);  // its turn: the child took record 100 before it was killed
        fe.receive(&back);
        ADD_FAILURE() << "received from a killed peer";
    } catch (const ShmError& e) {
        EXPECT_EQ(e.kind(), ShmError::Kind::peer_died) << e.what();
        msg = e.what();
    }
    const double dt = seconds_since(t0);
    EXPECT_LT(dt, 5.0);
    EXPECT_NE(msg.find("the MB process (pid " + std::to_string(child) + ") stopped unexpectedly"), std::string::npos)
        << msg;
    EXPECT_NE(msg.find("killed by signal 9 (SIGKILL)"), std::string::npos) << msg;
    std::printf("[ShmLatency] killed peer noticed after %.0f ms: %s\n", dt * 1e3, msg.c_str());
    EXPECT_EQ(wait_exit(child), 1000 + SIGKILL);
    EXPECT_FALSE(segment_exists(name));
    EXPECT_TRUE(leftovers(getpid()).empty());
}

// The reverse: the FE side (creator) is killed; its MB peer notices. The creator is a middle
// process; the peer its child (our grandchild, re-parented to us as subreaper so we can reap it).
TEST(ShmChannel, KilledCreatorIsReportedToThePeer) {
    ASSERT_EQ(prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
    int up[2];
    ASSERT_EQ(pipe(up), 0);
    const pid_t middle = fork_child([&] {
        close(up[0]);
        ShmChannel fe = ShmChannel::create(1, 8, 8);
        const std::string name = fe.name();
        const pid_t grandchild = fork_child([&] {
            std::string msg = "no error";
            try {
                ShmChannel mb = ShmChannel::open(name, 1, 8, 8);
                double x;
                mb.receive(&x);
            } catch (const ShmError& e) {
                msg = e.what();
            }
            msg.resize(1024, '\0');
            return write(up[1], msg.data(), msg.size()) == 1024 ? 0 : 1;
        });
        fe.expect_peer(grandchild);
        fe.wait_attached();
        if (write(up[1], &grandchild, sizeof grandchild) != sizeof grandchild) return 1;
        for (;;) pause();  // until killed
    });
    close(up[1]);
    pid_t grandchild = 0;
    ASSERT_EQ(read_with_timeout(up[0], &grandchild, sizeof grandchild, 10.0), sizeof grandchild);
    ASSERT_EQ(kill(middle, SIGKILL), 0);
    const auto t0 = Clock::now();
    EXPECT_EQ(wait_exit(middle), 1000 + SIGKILL);
    char buf[1024] = {};
    const std::size_t got = read_with_timeout(up[0], buf, sizeof buf, 10.0);
    const double dt = seconds_since(t0);
    close(up[0]);
    EXPECT_EQ(got, sizeof buf);
    EXPECT_EQ(wait_exit(grandchild), 0);
    prctl(PR_SET_CHILD_SUBREAPER, 0);
    const std::string msg(buf);
    EXPECT_LT(dt, 5.0);
    EXPECT_NE(msg.find("the FE process (pid " + std::to_string(middle) + ") stopped unexpectedly"), std::string::npos)
        << msg;
    EXPECT_TRUE(leftovers(middle).empty());
}

TEST(ShmChannel, LivenessOfAnExitedProcess) {
    const pid_t child = fork_child([] { return 3; });
    const LivenessCheck check = liveness::process();
    std::string how;
    const auto t0 = Clock::now();
    while ((how = check(child)).empty() && seconds_since(t0) < 5.0) usleep(1000);
    EXPECT_EQ(how, "exited with status 3");
    EXPECT_EQ(wait_exit(child), 3);  // still there to reap
    EXPECT_EQ(check(child), "the process no longer exists");
    EXPECT_EQ(check(getpid()), "");
    EXPECT_EQ(liveness::parent_watch()(getpid()), "");

    const pid_t killed = fork_child([] {
        for (;;) pause();
        return 0;
    });
    kill(killed, SIGTERM);
    int status = 0;
    waitpid(killed, &status, 0);
    EXPECT_EQ(liveness::describe_wait_status(status), "killed by signal 15 (SIGTERM)");
}

TEST(ShmChannel, PeerMarkedFailedStopsTheOtherSideWithItsMessage) {
    int park[2];
    ASSERT_EQ(pipe(park), 0);
    ShmChannel fe = ShmChannel::create(1, 8, 8);
    const std::string name = fe.name();
    const pid_t child = fork_child([&] {
        close(park[1]);
        ShmChannel mb = ShmChannel::open(name, 1, 8, 8);
        usleep(100000);  // the FE side is asleep in its receive by now
        mb.mark_failed("contact search lost at t = 1.25 s (pantograph 1)");
        park_on(park[0]);
        return 0;
    });
    close(park[0]);
    double x;
    const auto t0 = Clock::now();
    try {
        fe.receive(&x);
        ADD_FAILURE() << "received";
    } catch (const ShmError& e) {
        EXPECT_EQ(e.kind(), ShmError::Kind::peer_failed) << e.what();
        EXPECT_NE(std::string(e.what()).find("the MB side (pid " + std::to_string(child) +
                                             ") failed: contact search lost at t = 1.25 s (pantograph 1)"),
                  std::string::npos)
            << e.what();
    }
    std::printf("[ShmLatency] peer failure seen %.1f ms after the receive started (peer marked it at ~100 ms)\n",
                seconds_since(t0) * 1e3);
    close(park[1]);
    EXPECT_EQ(wait_exit(child), 0);
}

TEST(ShmChannel, PeerFinishedAfterItsLastRecord) {
    ShmChannel fe = ShmChannel::create(1, 8, 8);
    const std::string name = fe.name();
    const pid_t child = fork_child([&] {
        ShmChannel mb = ShmChannel::open(name, 1, 8, 8);
        double x;
        const double t = mb.receive(&x);
        x *= 2;
        mb.send(&x, t);
        mb.mark_finished();
        return 0;
    });
    double x = 21.0;
    fe.send(&x, 0.5);
    EXPECT_EQ(wait_exit(child), 0);  // finished (and gone) before the FE side reads its last record
    EXPECT_EQ(fe.receive(&x), 0.5);
    EXPECT_EQ(x, 42.0);
    try {
        fe.send(&x, 1.0);  // its turn: the record was taken
        fe.receive(&x);
        ADD_FAILURE() << "received after finish";
    } catch (const ShmError& e) {
        EXPECT_EQ(e.kind(), ShmError::Kind::peer_finished) << e.what();
        EXPECT_NE(std::string(e.what()).find("finished the run while the FE side was waiting for MB→FE record 2"),
                  std::string::npos)
            << e.what();
    }
}

TEST(ShmChannel, SilentPeerTimesOut) {
    int park[2];
    ASSERT_EQ(pipe(park), 0);
    ShmOptions opt;
    opt.timeout_s = 0.5;
    ShmChannel fe = ShmChannel::create(1, 8, 8, opt);
    const std::string name = fe.name();
    const pid_t child = fork_child([&] {
        close(park[1]);
        ShmChannel mb = ShmChannel::open(name, 1, 8, 8);
        park_on(park[0]);  // alive, attached, never answers
        mb.mark_finished();
        return 0;
    });
    close(park[0]);
    double x = 1.0;
    fe.send(&x, 0.0);
    const auto t0 = Clock::now();
    try {
        fe.receive(&x);
        ADD_FAILURE() << "received";
    } catch (const ShmError& e) {
        EXPECT_EQ(e.kind(), ShmError::Kind::timeout) << e.what();
        EXPECT_NE(std::string(e.what()).find("no progress for 0.5 s"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("pid " + std::to_string(child) + ", still alive"), std::string::npos)
            << e.what();
    }
    const double dt = seconds_since(t0);
    EXPECT_GE(dt, 0.45);
    EXPECT_LT(dt, 3.0);
    close(park[1]);
    EXPECT_EQ(wait_exit(child), 0);
}
