#include "cosim/protocol.hpp"

#include <algorithm>
#include <cmath>

namespace railcosim::cosim {

ContactLoad LoadExtrapolator::at(double t) const {
    if (!have_prev_) {
        ContactLoad l = last_;
        l.time_s = t;
        return l;
    }
    const double w = (t - last_.time_s) / (last_.time_s - prev_.time_s);
    auto norm = [](const double* f) { return std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]); };
    const double f_last = norm(last_.force_W), f_prev = norm(prev_.force_W);
    const double magnitude = std::max(0.0, f_last + w * (f_last - f_prev));
    // Direction of the latest force, or of the previous one when the latest is zero (contact lost).
    const ContactLoad& dir = f_last > 0.0 ? last_ : prev_;
    const double f_dir = f_last > 0.0 ? f_last : f_prev;
    ContactLoad l;
    l.time_s = t;
    l.in_contact = magnitude > 0.0 ? std::max(last_.in_contact, 1) : 0;
    for (int i = 0; i < 3; ++i) {
        l.force_W[i] = f_dir > 0.0 ? magnitude * dir.force_W[i] / f_dir : 0.0;
        l.point_W[i] = last_.point_W[i] + w * (last_.point_W[i] - prev_.point_W[i]);
    }
    return l;
}

}  // namespace railcosim::cosim
