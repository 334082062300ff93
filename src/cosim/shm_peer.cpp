#include "cosim/shm_peer.hpp"

#include <cstring>
#include <fmt/format.h>

namespace railcosim::cosim {

ShmMbProxy::ShmMbProxy(ShmChannel& channel, int pantographs)
    : ch_(channel), n_(pantographs), request_(request_bytes(static_cast<std::size_t>(pantographs))),
      reply_(reply_bytes(static_cast<std::size_t>(pantographs))) {
    RAILCOSIM_CHECK(ch_.send_bytes() == request_.size() && ch_.receive_bytes() == reply_.size(),
                    "shared-memory channel sized for another number of pantographs");
}

void ShmMbProxy::call(Request r, double t, std::span<const ContactLoad> loads, std::span<PantographOutput> out) {
    FeRequestHeader h;
    h.request = static_cast<std::uint32_t>(r);
    h.count = static_cast<std::uint32_t>(n_);
    h.t_next_s = t;
    std::memcpy(request_.data(), &h, sizeof h);
    if (!loads.empty()) std::memcpy(request_.data() + sizeof h, loads.data(), loads.size_bytes());
    else std::memset(request_.data() + sizeof h, 0, request_.size() - sizeof h);
    ch_.send(request_.data(), t);
    ch_.receive(reply_.data());
    if (!out.empty()) std::memcpy(out.data(), reply_.data(), out.size_bytes());
}

void ShmMbProxy::describe(std::span<PantographOutput> out) { call(Request::Describe, 0.0, {}, out); }
void ShmMbProxy::start(double t0_s, std::span<const ContactLoad> loads, std::span<PantographOutput> out) {
    call(Request::Start, t0_s, loads, out);
}
void ShmMbProxy::step_to(double t_next_s, std::span<const ContactLoad> loads, std::span<PantographOutput> out) {
    call(Request::Step, t_next_s, loads, out);
}
void ShmMbProxy::finish() {
    call(Request::Finish, 0.0, {}, {});
    ch_.mark_finished();
}

void serve_mb(ShmChannel& channel, MbSubsystem& local) {
    const auto n = static_cast<std::size_t>(local.pantographs());
    std::vector<unsigned char> request(request_bytes(n));
    std::vector<ContactLoad> loads(n);
    std::vector<PantographOutput> out(n);
    try {
        for (;;) {
            channel.receive(request.data());
            FeRequestHeader h;
            std::memcpy(&h, request.data(), sizeof h);
            if (h.count != n)
                throw ShmError(ShmError::Kind::protocol,
                               fmt::format("the FE side sent {} pantograph records, the MB side has {}", h.count, n));
            std::memcpy(loads.data(), request.data() + sizeof h, n * sizeof(ContactLoad));
            const auto r = static_cast<Request>(h.request);
            switch (r) {
            case Request::Describe: local.describe(out); break;
            case Request::Start: local.start(h.t_next_s, loads, out); break;
            case Request::Step: local.step_to(h.t_next_s, loads, out); break;
            case Request::Finish: local.finish(); break;
            default:
                throw ShmError(ShmError::Kind::protocol, fmt::format("unknown request {} from the FE side", h.request));
            }
            channel.send(out.data(), h.t_next_s);
            if (r == Request::Finish) {
                channel.mark_finished();
                return;
            }
        }
    } catch (const ShmError&) {
        throw;  // the channel itself failed: nothing more to tell the peer through it
    } catch (const std::exception& e) {
        channel.mark_failed(e.what());
        throw;
    }
}

}  // namespace railcosim::cosim
