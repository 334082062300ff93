// Checks on track frames shared by the geometry tests.
#pragma once

#include <Eigen/Dense>

namespace railcosim::geometry::testing {

// Largest entry of |RᵀR − I|: 0 for an orthonormal frame.
inline double orthonormality_error(const Eigen::Matrix3d& R) {
    return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

}  // namespace railcosim::geometry::testing
