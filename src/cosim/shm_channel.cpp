// Shared-memory channel (see shm_channel.hpp and docs/cosim-shm.md).
#include "cosim/shm_channel.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <linux/futex.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "railcosim/cosim_shm.h"

namespace railcosim::cosim {

static_assert(std::atomic_ref<std::uint32_t>::is_always_lock_free);

namespace {

using Clock = std::chrono::steady_clock;

std::atomic_ref<std::uint32_t> word(std::uint32_t& w) { return std::atomic_ref<std::uint32_t>(w); }
std::atomic_ref<std::int32_t> word(std::int32_t& w) { return std::atomic_ref<std::int32_t>(w); }

void cpu_pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    asm volatile("yield" ::: "memory");
#endif
}

// Cross-process futex (no FUTEX_PRIVATE_FLAG: the word lives in a shared mapping).
void futex_wait(std::uint32_t* addr, std::uint32_t expected, double timeout_s) {
    timespec ts{};
    if (timeout_s < 0.0) timeout_s = 0.0;
    ts.tv_sec = static_cast<time_t>(timeout_s);
    ts.tv_nsec = static_cast<long>((timeout_s - static_cast<double>(ts.tv_sec)) * 1e9);
    syscall(SYS_futex, addr, FUTEX_WAIT, expected, &ts, nullptr, 0);  // EAGAIN/ETIMEDOUT/EINTR: the caller re-checks
}

void futex_wake(std::uint32_t* addr) { syscall(SYS_futex, addr, FUTEX_WAKE, INT_MAX, nullptr, nullptr, 0); }

std::string errno_text(int err) { return std::string(std::strerror(err)) + " (errno " + std::to_string(err) + ")"; }

[[noreturn]] void fail(ShmError::Kind kind, const std::string& name, const std::string& what) {
    throw ShmError(kind, "shared-memory channel " + (name.empty() ? std::string("(unnamed)") : name) + ": " + what);
}

std::uint64_t record_bytes(std::uint64_t payload) { return RCOSIM_SHM_RECORD_BYTES(payload); }

std::string signal_text(int sig) {
    const char* abbrev = sigabbrev_np(sig);
    return "signal " + std::to_string(sig) + (abbrev ? " (SIG" + std::string(abbrev) + ")" : std::string());
}

std::string dir_name(unsigned dir) { return dir == RCOSIM_DIR_FE_TO_MB ? "FE→MB" : "MB→FE"; }

std::string bounded_string(const char* text, std::size_t max) { return std::string(text, strnlen(text, max)); }

}  // namespace

// ---- liveness ------------------------------------------------------------------------------------

namespace liveness {

std::string describe_wait_status(int status) {
    if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
    if (WIFSIGNALED(status))
        return "killed by " + signal_text(WTERMSIG(status)) + (WCOREDUMP(status) ? ", core dumped" : "");
    return "stopped (wait status " + std::to_string(status) + ")";
}

namespace {
std::string check_process(pid_t pid) {
    if (pid <= 0) return "";
    siginfo_t info{};
    // A child of ours: ask the kernel how it ended, without reaping it.
    if (waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0) {
        if (info.si_pid == 0) return "";  // a child that is still running
        if (info.si_code == CLD_EXITED) return "exited with status " + std::to_string(info.si_status);
        if (info.si_code == CLD_KILLED) return "killed by " + signal_text(info.si_status);
        if (info.si_code == CLD_DUMPED) return "killed by " + signal_text(info.si_status) + ", core dumped";
        return "ended";
    }
    // Not our child (ECHILD): it exists as long as kill(pid, 0) finds it and it is not a zombie.
    if (kill(pid, 0) != 0 && errno == ESRCH) return "the process no longer exists";
    char path[64];
    std::snprintf(path, sizeof path, "/proc/%d/stat", static_cast<int>(pid));
    if (FILE* f = std::fopen(path, "re")) {
        char buf[512];
        std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
        std::fclose(f);
        buf[n] = '\0';
        // "pid (comm) S ...": comm may hold spaces and parentheses; the state follows the last ')'.
        if (const char* close = std::strrchr(buf, ')'); close && close[1] == ' ' && close[2] == 'Z')
            return "exited (a zombie not yet reaped by its parent)";
    }
    return "";
}
}  // namespace

LivenessCheck process() { return [](pid_t pid) { return check_process(pid); }; }

LivenessCheck parent_watch() {
    const pid_t parent = getppid();
    return [parent](pid_t pid) {
        if (const pid_t now = getppid(); now != parent)
            return "its parent process (pid " + std::to_string(parent) + ") ended; this process now belongs to pid " +
                   std::to_string(now);
        return check_process(pid);
    };
}

}  // namespace liveness

// ---- names -----------------------------------------------------------------------------------------

bool is_valid_shm_name(std::string_view name) {
    constexpr std::string_view prefix = RCOSIM_SHM_NAME_PREFIX;
    if (name.size() >= RCOSIM_SHM_NAME_MAX || name.substr(0, prefix.size()) != prefix) return false;
    std::string_view rest = name.substr(prefix.size());
    std::size_t i = 0;
    while (i < rest.size() && rest[i] >= '0' && rest[i] <= '9') ++i;
    if (i == 0 || i > 10 || i >= rest.size() || rest[i] != '-') return false;
    std::string_view hex = rest.substr(i + 1);
    if (hex.size() != 32) return false;
    for (char c : hex)
        if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
    return true;
}

std::size_t remove_stale_segments() {
    std::size_t removed = 0;
    DIR* dir = opendir("/dev/shm");
    if (!dir) return 0;
    while (dirent* e = readdir(dir)) {
        const std::string name = std::string("/") + e->d_name;
        if (!is_valid_shm_name(name)) continue;
        const long pid = std::strtol(name.c_str() + std::strlen(RCOSIM_SHM_NAME_PREFIX), nullptr, 10);
        struct stat st{};
        if (fstatat(dirfd(dir), e->d_name, &st, AT_SYMLINK_NOFOLLOW) != 0 || st.st_uid != geteuid()) continue;
        if (pid > 0 && pid <= INT_MAX && kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH &&
            shm_unlink(name.c_str()) == 0)
            ++removed;
    }
    closedir(dir);
    return removed;
}

// ---- creation and opening ------------------------------------------------------------------------

namespace {
void check_sizes(const std::string& name, std::size_t bytes_fe_to_mb, std::size_t bytes_mb_to_fe) {
    if (bytes_fe_to_mb > RCOSIM_SHM_MAX_PAYLOAD_BYTES || bytes_mb_to_fe > RCOSIM_SHM_MAX_PAYLOAD_BYTES)
        fail(ShmError::Kind::layout, name,
             "payload sizes " + std::to_string(bytes_fe_to_mb) + " / " + std::to_string(bytes_mb_to_fe) +
                 " bytes exceed the limit of " + std::to_string(RCOSIM_SHM_MAX_PAYLOAD_BYTES) + " bytes");
}
}  // namespace

ShmChannel ShmChannel::create(std::uint32_t items, std::size_t bytes_fe_to_mb, std::size_t bytes_mb_to_fe,
                              ShmOptions options) {
    check_sizes("", bytes_fe_to_mb, bytes_mb_to_fe);

    unsigned char rnd[16];
    for (std::size_t got = 0; got < sizeof rnd;) {
        ssize_t n = getrandom(rnd + got, sizeof rnd - got, 0);
        if (n < 0) {
            if (errno == EINTR) continue;
            fail(ShmError::Kind::system, "", "getrandom() failed: " + errno_text(errno));
        }
        got += static_cast<std::size_t>(n);
    }
    char hex[33];
    for (std::size_t i = 0; i < sizeof rnd; ++i) std::snprintf(hex + 2 * i, 3, "%02x", rnd[i]);

    ShmChannel ch;
    ch.name_ = std::string(RCOSIM_SHM_NAME_PREFIX) + std::to_string(getpid()) + "-" + hex;
    ch.creator_ = true;
    ch.items_ = items;
    ch.send_bytes_ = bytes_fe_to_mb;
    ch.receive_bytes_ = bytes_mb_to_fe;
    ch.options_ = options;

    const std::uint64_t off0 = RCOSIM_SHM_HEADER_BYTES;
    const std::uint64_t off1 = off0 + record_bytes(bytes_fe_to_mb);
    const std::uint64_t total = off1 + record_bytes(bytes_mb_to_fe);

    int fd = shm_open(ch.name_.c_str(), O_CREAT | O_EXCL | O_RDWR | O_CLOEXEC, S_IRUSR | S_IWUSR);
    if (fd < 0) fail(ShmError::Kind::system, ch.name_, "shm_open(O_CREAT | O_EXCL) failed: " + errno_text(errno));
    ch.linked_ = true;  // from here on, ~ShmChannel removes the name
    if (fchmod(fd, S_IRUSR | S_IWUSR) != 0 || ftruncate(fd, static_cast<off_t>(total)) != 0) {
        int err = errno;
        ::close(fd);
        fail(ShmError::Kind::system, ch.name_, "sizing the segment to " + std::to_string(total) +
                                                   " bytes failed: " + errno_text(err));
    }
    void* base = mmap(nullptr, total, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    int err = errno;
    ::close(fd);  // the mapping keeps the segment
    if (base == MAP_FAILED) fail(ShmError::Kind::system, ch.name_, "mmap failed: " + errno_text(err));
    ch.header_ = static_cast<rcosim_shm_header*>(base);
    ch.region_bytes_ = total;

    rcosim_shm_header* h = ch.header_;  // zero-filled by ftruncate
    h->layout_version = RCOSIM_SHM_LAYOUT_VERSION;
    h->header_bytes = RCOSIM_SHM_HEADER_BYTES;
    h->region_bytes = total;
    h->items = items;
    h->payload_bytes[RCOSIM_DIR_FE_TO_MB] = bytes_fe_to_mb;
    h->payload_bytes[RCOSIM_DIR_MB_TO_FE] = bytes_mb_to_fe;
    h->record_offset[RCOSIM_DIR_FE_TO_MB] = off0;
    h->record_offset[RCOSIM_DIR_MB_TO_FE] = off1;
    h->creator_pid = getpid();
    word(h->status[RCOSIM_SIDE_FE]).store(RCOSIM_STATUS_RUNNING, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    std::memcpy(h->magic, RCOSIM_SHM_MAGIC, RCOSIM_SHM_MAGIC_BYTES);  // last: the header is complete
    return ch;
}

ShmChannel ShmChannel::open(const std::string& name, std::uint32_t items, std::size_t bytes_fe_to_mb,
                            std::size_t bytes_mb_to_fe, ShmOptions options) {
    if (!is_valid_shm_name(name))
        fail(ShmError::Kind::bad_name, name,
             "not a railcosim channel name (expected \"/railcosim-<pid>-<32 lowercase hex digits>\")");
    check_sizes(name, bytes_fe_to_mb, bytes_mb_to_fe);

    int fd = shm_open(name.c_str(), O_RDWR | O_CLOEXEC, 0);
    if (fd < 0) {
        int err = errno;
        if (err == ENOENT)
            fail(ShmError::Kind::system, name,
                 "no such segment (the FE side has not created it, has stopped, or another peer has already "
                 "attached and removed the name)");
        fail(ShmError::Kind::system, name, "shm_open failed: " + errno_text(err));
    }
    struct stat st{};
    if (fstat(fd, &st) != 0) {
        int err = errno;
        ::close(fd);
        fail(ShmError::Kind::system, name, "fstat failed: " + errno_text(err));
    }
    if (st.st_uid != geteuid() || (st.st_mode & 077) != 0) {
        ::close(fd);
        char mode[8];
        std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
        fail(ShmError::Kind::layout, name,
             "refused: the segment belongs to uid " + std::to_string(st.st_uid) + " with mode " + mode +
                 "; expected uid " + std::to_string(geteuid()) + " and mode 0600 (owner only)");
    }
    if (st.st_size < static_cast<off_t>(RCOSIM_SHM_HEADER_BYTES)) {
        ::close(fd);
        fail(ShmError::Kind::layout, name,
             "field 'region_bytes' differs: the segment is " + std::to_string(st.st_size) +
                 " bytes, smaller than the header (" + std::to_string(RCOSIM_SHM_HEADER_BYTES) + " bytes)");
    }
    const auto mapped = static_cast<std::size_t>(st.st_size);
    void* base = mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    int err = errno;
    ::close(fd);
    if (base == MAP_FAILED) fail(ShmError::Kind::system, name, "mmap failed: " + errno_text(err));

    ShmChannel ch;  // from here on, ~ShmChannel unmaps on any error (not the creator: never unlinks)
    ch.header_ = static_cast<rcosim_shm_header*>(base);
    ch.region_bytes_ = mapped;
    ch.name_ = name;
    ch.creator_ = false;
    ch.items_ = items;
    ch.send_bytes_ = bytes_mb_to_fe;
    ch.receive_bytes_ = bytes_fe_to_mb;
    ch.options_ = options;
    rcosim_shm_header* h = ch.header_;

    char magic[RCOSIM_SHM_MAGIC_BYTES];
    std::memcpy(magic, h->magic, sizeof magic);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (std::memcmp(magic, RCOSIM_SHM_MAGIC, RCOSIM_SHM_MAGIC_BYTES) != 0) {
        char got[3 * RCOSIM_SHM_MAGIC_BYTES] = {};
        for (unsigned i = 0; i < RCOSIM_SHM_MAGIC_BYTES; ++i)
            std::snprintf(got + 3 * i, 4, i + 1 < RCOSIM_SHM_MAGIC_BYTES ? "%02x " : "%02x",
                          static_cast<unsigned char>(magic[i]));
        fail(ShmError::Kind::layout, name,
             "field 'magic' differs: the region has " + std::string(got) + ", this side expects 52 43 4f 53 49 4d 00 01 "
             "(\"RCOSIM\\0\\1\"); not a railcosim channel");
    }
    auto field = [&](const char* what, std::uint64_t region, std::uint64_t expected) {
        if (region != expected)
            fail(ShmError::Kind::layout, name,
                 std::string("field '") + what + "' differs: the region has " + std::to_string(region) +
                     ", this side expects " + std::to_string(expected));
    };
    field("layout_version", h->layout_version, RCOSIM_SHM_LAYOUT_VERSION);
    field("header_bytes", h->header_bytes, RCOSIM_SHM_HEADER_BYTES);
    field("region_bytes (header vs segment size)", h->region_bytes, mapped);
    field("items", h->items, items);
    field("payload_bytes[FE→MB]", h->payload_bytes[RCOSIM_DIR_FE_TO_MB], bytes_fe_to_mb);
    field("payload_bytes[MB→FE]", h->payload_bytes[RCOSIM_DIR_MB_TO_FE], bytes_mb_to_fe);
    const std::uint64_t off0 = RCOSIM_SHM_HEADER_BYTES;
    const std::uint64_t off1 = off0 + record_bytes(bytes_fe_to_mb);
    field("record_offset[FE→MB]", h->record_offset[RCOSIM_DIR_FE_TO_MB], off0);
    field("record_offset[MB→FE]", h->record_offset[RCOSIM_DIR_MB_TO_FE], off1);
    field("region_bytes", h->region_bytes, off1 + record_bytes(bytes_mb_to_fe));

    const std::uint32_t fe_status = word(h->status[RCOSIM_SIDE_FE]).load(std::memory_order_acquire);
    if (fe_status != RCOSIM_STATUS_RUNNING) {
        std::string msg = bounded_string(h->message[RCOSIM_SIDE_FE], RCOSIM_SHM_MESSAGE_BYTES);
        fail(ShmError::Kind::peer_failed, name,
             std::string("the FE side is no longer running (") +
                 (fe_status == RCOSIM_STATUS_FINISHED ? "finished" : "failed") + (msg.empty() ? "" : ": " + msg) + ")");
    }
    std::uint32_t expected_attach = RCOSIM_ATTACH_WAITING;
    if (!word(h->attached).compare_exchange_strong(expected_attach, RCOSIM_ATTACH_DONE, std::memory_order_acq_rel))
        fail(ShmError::Kind::protocol, name, "another MB side has already attached to this region");
    word(h->peer_pid).store(getpid(), std::memory_order_release);
    word(h->status[RCOSIM_SIDE_MB]).store(RCOSIM_STATUS_RUNNING, std::memory_order_release);
    futex_wake(&h->attached);
    shm_unlink(name.c_str());  // the name has served its purpose; ENOENT if the creator was quicker
    ch.attached_ = true;
    if (h->creator_pid == getppid()) ch.liveness_ = liveness::parent_watch();
    return ch;
}

// ---- lifetime --------------------------------------------------------------------------------------

ShmChannel::ShmChannel(ShmChannel&& o) noexcept { *this = std::move(o); }

ShmChannel& ShmChannel::operator=(ShmChannel&& o) noexcept {
    if (this == &o) return *this;
    close_();
    header_ = std::exchange(o.header_, nullptr);
    region_bytes_ = std::exchange(o.region_bytes_, 0);
    fd_ = std::exchange(o.fd_, -1);
    name_ = std::move(o.name_);
    creator_ = o.creator_;
    linked_ = std::exchange(o.linked_, false);
    attached_ = o.attached_;
    items_ = o.items_;
    send_bytes_ = o.send_bytes_;
    receive_bytes_ = o.receive_bytes_;
    sent_ = o.sent_;
    received_ = o.received_;
    mean_wait_s_[0] = o.mean_wait_s_[0];
    mean_wait_s_[1] = o.mean_wait_s_[1];
    expected_peer_ = o.expected_peer_;
    liveness_ = std::move(o.liveness_);
    options_ = o.options_;
    return *this;
}

ShmChannel::~ShmChannel() { close_(); }

void ShmChannel::unlink_() noexcept {
    if (linked_) {
        shm_unlink(name_.c_str());
        linked_ = false;
    }
}

void ShmChannel::close_() noexcept {
    if (header_) {
        const unsigned self = creator_ ? RCOSIM_SIDE_FE : RCOSIM_SIDE_MB;
        const std::uint32_t st = word(header_->status[self]).load(std::memory_order_acquire);
        const bool peer_there =
            attached_ || word(header_->attached).load(std::memory_order_acquire) == RCOSIM_ATTACH_DONE;
        if (peer_there && (st == RCOSIM_STATUS_RUNNING || st == RCOSIM_STATUS_NONE))
            set_status(RCOSIM_STATUS_FAILED, "the " + self_side() + " side closed the channel without finishing");
        munmap(header_, region_bytes_);
        header_ = nullptr;
    }
    unlink_();
    if (fd_ >= 0) {
        ::close(fd_);
        fd_ = -1;
    }
}

// ---- status ----------------------------------------------------------------------------------------

pid_t ShmChannel::peer_pid() const {
    if (!header_) return 0;
    if (!creator_) return header_->creator_pid;
    return word(header_->peer_pid).load(std::memory_order_acquire);
}

pid_t ShmChannel::watched_pid() const {
    if (creator_ && expected_peer_ > 0) return expected_peer_;
    return peer_pid();
}

void ShmChannel::set_status(std::uint32_t status, std::string_view message) {
    const unsigned self = creator_ ? RCOSIM_SIDE_FE : RCOSIM_SIDE_MB;
    char* buf = header_->message[self];
    const std::size_t n = std::min<std::size_t>(message.size(), RCOSIM_SHM_MESSAGE_BYTES - 1);
    std::memcpy(buf, message.data(), n);
    std::memset(buf + n, 0, RCOSIM_SHM_MESSAGE_BYTES - n);
    word(header_->status[self]).store(status, std::memory_order_release);
    // Wake a peer sleeping on any word so it sees the new status now, not at the end of its slice.
    futex_wake(&header_->attached);
    futex_wake(&out_record()->turn);
    futex_wake(&in_record()->turn);
}

void ShmChannel::mark_finished() {
    if (header_) set_status(RCOSIM_STATUS_FINISHED, "");
}

void ShmChannel::mark_failed(std::string_view message) {
    if (header_) set_status(RCOSIM_STATUS_FAILED, message);
}

// ---- records ---------------------------------------------------------------------------------------

rcosim_shm_record* ShmChannel::out_record() const {
    const unsigned dir = creator_ ? RCOSIM_DIR_FE_TO_MB : RCOSIM_DIR_MB_TO_FE;
    return reinterpret_cast<rcosim_shm_record*>(reinterpret_cast<unsigned char*>(header_) + header_->record_offset[dir]);
}

rcosim_shm_record* ShmChannel::in_record() const {
    const unsigned dir = creator_ ? RCOSIM_DIR_MB_TO_FE : RCOSIM_DIR_FE_TO_MB;
    return reinterpret_cast<rcosim_shm_record*>(reinterpret_cast<unsigned char*>(header_) + header_->record_offset[dir]);
}

void ShmChannel::fail_with_peer_state(std::uint32_t peer_status, const char* what) {
    const unsigned peer = creator_ ? RCOSIM_SIDE_MB : RCOSIM_SIDE_FE;
    const std::string who = "the " + peer_side() + " side (pid " + std::to_string(peer_pid()) + ")";
    if (peer_status == RCOSIM_STATUS_FAILED) {
        std::string msg = bounded_string(header_->message[peer], RCOSIM_SHM_MESSAGE_BYTES);
        fail(ShmError::Kind::peer_failed, name_,
             who + " failed: " + (msg.empty() ? std::string("(no message)") : msg) + " [the " + self_side() +
                 " side was waiting for " + what + "]");
    }
    fail(ShmError::Kind::peer_finished, name_,
         who + " finished the run while the " + self_side() + " side was waiting for " + what);
}

std::string ShmChannel::describe_wait(Wait what) const {
    const unsigned dir_out = creator_ ? RCOSIM_DIR_FE_TO_MB : RCOSIM_DIR_MB_TO_FE;
    const unsigned dir_in = creator_ ? RCOSIM_DIR_MB_TO_FE : RCOSIM_DIR_FE_TO_MB;
    switch (what) {
        case Wait::attach: return "the MB side to attach";
        case Wait::send:
            return "its turn to write " + dir_name(dir_out) + " record " + std::to_string(sent_ + 1) +
                   " (the " + peer_side() + " side had not taken record " + std::to_string(sent_) + ")";
        case Wait::receive: return dir_name(dir_in) + " record " + std::to_string(received_ + 1);
    }
    return "";
}

void ShmChannel::wait_for(std::uint32_t* w, std::uint32_t want, Wait what_kind, rcosim_shm_record* rec) {
    const bool attach_wait = what_kind == Wait::attach;
    auto flag = std::atomic_ref<std::uint32_t>(*w);
    if (flag.load(std::memory_order_acquire) == want) return;

    const auto t0 = Clock::now();
    // Record how long waits of this kind take, so the next spin can cover a typical one.
    double* mean = what_kind == Wait::attach ? nullptr : &mean_wait_s_[what_kind == Wait::send ? 0 : 1];
    struct Track {
        double* mean;
        Clock::time_point t0;
        ~Track() {
            if (mean) *mean += 0.125 * (std::chrono::duration<double>(Clock::now() - t0).count() - *mean);
        }
    } track{mean, t0};
    double spin_s = options_.spin_s;
    if (mean && *mean > 0.0 && *mean < options_.adaptive_spin_max_s)
        spin_s = std::max(spin_s, std::min(1.5 * *mean, options_.adaptive_spin_max_s));
    const auto spin_end = t0 + std::chrono::duration<double>(spin_s);
    auto next_yield = t0 + std::chrono::duration<double>(std::max(options_.spin_s, 20e-6));
    for (unsigned n = 1;; ++n) {
        cpu_pause();
        if (flag.load(std::memory_order_acquire) == want) return;
        if ((n & 31u) == 0) {
            const auto now = Clock::now();
            if (now >= spin_end) break;
            if (now >= next_yield) {  // a long spin: let a peer that shares this CPU run
                sched_yield();
                next_yield = now + std::chrono::microseconds(20);
            }
        }
    }

    const double limit_s = attach_wait ? options_.attach_timeout_s : options_.timeout_s;
    const unsigned peer = creator_ ? RCOSIM_SIDE_MB : RCOSIM_SIDE_FE;
    LivenessCheck fallback;
    const LivenessCheck& alive = liveness_ ? liveness_ : (fallback = liveness::process());
    const auto poll = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.poll_s));
    auto last_live = Clock::now();
    for (;;) {
        const std::uint32_t seen = flag.load(std::memory_order_acquire);
        if (seen == want) return;
        if (!attach_wait) {
            const std::uint32_t ps = word(header_->status[peer]).load(std::memory_order_acquire);
            if (ps == RCOSIM_STATUS_FINISHED || ps == RCOSIM_STATUS_FAILED) {
                if (flag.load(std::memory_order_acquire) == want) return;  // its last record came first
                fail_with_peer_state(ps, describe_wait(what_kind).c_str());
            }
        }
        // Liveness costs a system call or two: not before the first sleep (the usual wait ends
        // there), then once per poll slice.
        const auto now = Clock::now();
        if (const pid_t pid = watched_pid(); pid > 0 && now - last_live >= poll) {
            last_live = now;
            if (std::string how = alive(pid); !how.empty()) {
                if (flag.load(std::memory_order_acquire) == want) return;
                fail(ShmError::Kind::peer_died, name_,
                     "the " + peer_side() + " process (pid " + std::to_string(pid) + ") stopped unexpectedly (" + how +
                         ") while the " + self_side() + " side was waiting for " + describe_wait(what_kind));
            }
        }
        const double elapsed = std::chrono::duration<double>(now - t0).count();
        if (elapsed >= limit_s) {
            const pid_t pid = watched_pid();
            char secs[32];
            std::snprintf(secs, sizeof secs, "%.3g", limit_s);
            fail(ShmError::Kind::timeout, name_,
                 "no progress for " + std::string(secs) + " s: the " + self_side() + " side waited for " + describe_wait(what_kind) +
                     ", but the " + peer_side() + " side" +
                     (pid > 0 ? " (pid " + std::to_string(pid) + ", still alive)" : std::string()) +
                     " did not answer (timeout set by ShmOptions::" +
                     (attach_wait ? "attach_timeout_s" : "timeout_s") + ")");
        }
        const double slice = std::min(options_.poll_s, limit_s - elapsed);
        if (rec) std::atomic_ref<std::uint32_t>(rec->waiters).fetch_add(1, std::memory_order_seq_cst);
        futex_wait(w, seen, slice);
        if (rec) std::atomic_ref<std::uint32_t>(rec->waiters).fetch_sub(1, std::memory_order_seq_cst);
    }
}

void ShmChannel::wait_attached() {
    if (!header_) fail(ShmError::Kind::protocol, name_, "the channel is closed");
    if (attached_) return;
    try {
        wait_for(&header_->attached, RCOSIM_ATTACH_DONE, Wait::attach, nullptr);
    } catch (const ShmError& e) {
        unlink_();
        throw ShmError(e.kind(), std::string(e.what()) + "; the segment was removed");
    }
    unlink_();
    attached_ = true;
}

namespace {
void release(rcosim_shm_record* rec, std::uint32_t value) {
    std::atomic_ref<std::uint32_t>(rec->turn).store(value, std::memory_order_release);
    std::atomic_thread_fence(std::memory_order_seq_cst);  // pairs with the waiter's fetch_add on waiters
    if (std::atomic_ref<std::uint32_t>(rec->waiters).load(std::memory_order_relaxed) != 0) futex_wake(&rec->turn);
}
}  // namespace

void ShmChannel::send(const void* payload, double time_s) {
    if (!header_) fail(ShmError::Kind::protocol, name_, "send on a closed channel");
    if (!attached_) wait_attached();
    const unsigned self = creator_ ? RCOSIM_SIDE_FE : RCOSIM_SIDE_MB;
    if (word(header_->status[self]).load(std::memory_order_relaxed) != RCOSIM_STATUS_RUNNING)
        fail(ShmError::Kind::protocol, name_, "send after this side was marked finished or failed");
    rcosim_shm_record* rec = out_record();
    wait_for(&rec->turn, RCOSIM_TURN_WRITER, Wait::send, rec);
    if (send_bytes_) std::memcpy(reinterpret_cast<unsigned char*>(rec) + RCOSIM_SHM_RECORD_HEAD_BYTES, payload, send_bytes_);
    rec->time_s = time_s;
    rec->sequence = sent_ + 1;
    release(rec, RCOSIM_TURN_READER);
    ++sent_;
}

double ShmChannel::receive(void* payload) {
    if (!header_) fail(ShmError::Kind::protocol, name_, "receive on a closed channel");
    if (!attached_) wait_attached();
    rcosim_shm_record* rec = in_record();
    const unsigned dir = creator_ ? RCOSIM_DIR_MB_TO_FE : RCOSIM_DIR_FE_TO_MB;
    wait_for(&rec->turn, RCOSIM_TURN_READER, Wait::receive, rec);
    const std::uint64_t seq = rec->sequence;
    if (seq != received_ + 1)
        fail(ShmError::Kind::protocol, name_,
             "out of order: " + dir_name(dir) + " record has sequence number " + std::to_string(seq) + ", expected " +
                 std::to_string(received_ + 1));
    if (receive_bytes_)
        std::memcpy(payload, reinterpret_cast<unsigned char*>(rec) + RCOSIM_SHM_RECORD_HEAD_BYTES, receive_bytes_);
    const double t = rec->time_s;
    release(rec, RCOSIM_TURN_WRITER);
    ++received_;
    return t;
}

}  // namespace railcosim::cosim
