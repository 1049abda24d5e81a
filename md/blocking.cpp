#include "md/blocking.hpp"

#include <fmt/format.h>
#include <stdexcept>

namespace granshock::md {

Blocking::Blocking(int blocks, const std::vector<int>& replica_blocks, int min_groups) : blocks_(blocks) {
    if (blocks < 1 || min_groups < 2) throw std::invalid_argument("blocking: need at least one block and min_groups >= 2");
    for (long long size = 1;; size *= 2) {
        const long long groups = (blocks + size - 1) / size;
        if (size > 1 && groups < min_groups) break;
        std::vector<int> first;
        for (long long b = 0; b < blocks; b += size) first.push_back(static_cast<int>(b));
        first.push_back(blocks);
        first_.push_back(std::move(first));
        if (groups == 1) break;
    }
    if (replica_blocks.size() >= 2) {
        std::vector<int> first{0};
        for (int n : replica_blocks) {
            if (n < 1) throw std::invalid_argument("blocking: every replica needs at least one block");
            first.push_back(first.back() + n);
        }
        if (first.back() != blocks) throw std::invalid_argument("blocking: the replicas' blocks do not add up to the blocks");
        replica_level_ = levels();
        first_.push_back(std::move(first));
    }
}

ErrorPool::ErrorPool(const Blocking& b) : sum_(static_cast<std::size_t>(b.levels()), 0.0) {
    for (int l = 0; l < b.levels(); ++l) {
        const double G = b.groups(l);
        bias_.push_back(G > 1 ? std::sqrt(2.0 / (G - 1)) * std::exp(std::lgamma(G / 2) - std::lgamma((G - 1) / 2)) : 1.0);
    }
    replica_ = b.replica_level();
    if (replica_ >= 0) replicas_ = b.groups(replica_);
}

double ErrorPool::within_runs() const {
    double s = 1.0;
    for (int l = 1; l < levels(); ++l)
        if (l != replica_) s = std::max(s, ratio(l));
    return s;
}

double ErrorPool::scale() const {
    const double s = within_runs();
    return replicas_ >= Blocking::min_replicas ? std::max(s, between_replicas()) : s;
}

bool ErrorPool::plateau(double tolerance) const {
    const int L = replica_ >= 0 ? replica_ : levels(); // the merged levels (Blocking::merged_levels)
    if (L < 3) return false;
    return ratio(L - 1) <= (1.0 + tolerance) * ratio(L - 2);
}

std::string ErrorPool::describe(const Blocking& b) const {
    std::string s;
    for (int l = 0; l < levels(); ++l) {
        if (l == replica_) s += fmt::format(", replicas {}: {:.2f}", b.groups(l), ratio(l));
        else s += fmt::format("{}{}{}: {:.2f}", l ? ", " : "", b.groups(l), l ? "" : " blocks", ratio(l));
    }
    return s;
}

} // namespace granshock::md
