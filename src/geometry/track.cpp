#include "geometry/track.hpp"

#include <cmath>
#include <fmt/format.h>

namespace railcosim::geometry {

StraightTrack::StraightTrack(double heading_rad, Eigen::Vector3d origin_W)
    : origin_W_(std::move(origin_W)), heading_rad_(heading_rad) {
    const double c = std::cos(heading_rad), s = std::sin(heading_rad);
    R_WT_ << c, -s, 0.0,
             s,  c, 0.0,
             0.0, 0.0, 1.0;
}

TrackFrame StraightTrack::frame(double s_m) const {
    TrackFrame f;
    f.R_WT = R_WT_;
    f.p_W = origin_W_ + s_m * R_WT_.col(0);
    return f;
}

std::string StraightTrack::describe() const {
    return fmt::format("straight track, heading {:.3f} deg", heading_rad_ * 180.0 / M_PI);
}

}  // namespace railcosim::geometry
