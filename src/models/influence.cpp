#include "models/influence.hpp"

namespace railcosim::models {

InfluenceColumns::InfluenceColumns(fem::Newmark& nm, const fem::SlackBars& bars, int n, int capacity)
    : nm_(nm), bars_(bars), n_(n), cols_(static_cast<std::size_t>(capacity), Eigen::VectorXd::Zero(n)),
      key_of_slot_(static_cast<std::size_t>(capacity), -1), last_used_(static_cast<std::size_t>(capacity), -1),
      slot_of_key_(static_cast<std::size_t>(n) + bars.size(), -1), rhs_(Eigen::VectorXd::Zero(n)) {}

int InfluenceColumns::slot(int key, long step) {
    int s = slot_of_key_[static_cast<std::size_t>(key)];
    if (s >= 0) {
        last_used_[static_cast<std::size_t>(s)] = step;
        return s;
    }
    // Least recently used slot (lowest index on ties: deterministic); grow if all are in use this step.
    s = 0;
    for (std::size_t k = 1; k < last_used_.size(); ++k)
        if (last_used_[k] < last_used_[static_cast<std::size_t>(s)]) s = static_cast<int>(k);
    if (last_used_[static_cast<std::size_t>(s)] == step) {
        s = static_cast<int>(cols_.size());
        cols_.emplace_back(Eigen::VectorXd::Zero(n_));
        key_of_slot_.push_back(-1);
        last_used_.push_back(-1);
    }
    const auto us = static_cast<std::size_t>(s);
    if (key_of_slot_[us] >= 0) slot_of_key_[static_cast<std::size_t>(key_of_slot_[us])] = -1;
    rhs_.setZero();
    if (key < n_) {
        rhs_[key] = 1.0;
    } else {
        const auto b = static_cast<std::size_t>(key - n_);
        for (int k = 0; k < 6; ++k) {
            const int a = bars_.dofs(b)[static_cast<std::size_t>(k)];
            if (a >= 0) rhs_[a] += bars_.direction(b)[k];
        }
    }
    nm_.apply_inverse(rhs_, cols_[us]);
    ++computed_;
    key_of_slot_[us] = key;
    slot_of_key_[static_cast<std::size_t>(key)] = s;
    last_used_[us] = step;
    return s;
}

}  // namespace railcosim::models
