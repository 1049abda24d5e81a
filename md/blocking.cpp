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

ErrorPool::ErrorPool(const Blocking& b, const PoolShape& shape)
    : shape_(shape), levels_(b.levels()), merged_(b.merged_levels()), replica_(b.replica_level()) {
    if (shape.rows < 1 || shape.cols < 1) throw std::invalid_argument("error pool: needs at least one row and column");
    if (replica_ >= 0) replicas_ = b.groups(replica_);
    err_.reserve(static_cast<std::size_t>(shape.rows) * shape.cols * levels_);
}

void ErrorPool::add(const double* err) {
    if (err_.size() >= static_cast<std::size_t>(shape_.rows) * shape_.cols * levels_)
        throw std::logic_error("error pool: more values than its shape holds");
    err_.insert(err_.end(), err, err + levels_);
}

double ErrorPool::ratio(int level) const {
    double q = 0;
    long long n = 0;
    for (std::size_t i = 0; i < err_.size(); i += static_cast<std::size_t>(levels_))
        if (err_[i] > 0) {
            const double r = err_[i + static_cast<std::size_t>(level)] / err_[i];
            q += r * r;
            ++n;
        }
    if (level == 0 || n == 0) return 1.0; // err_0 / err_0, exactly
    return std::sqrt(q / static_cast<double>(n));
}

std::vector<double> ErrorPool::errors() const {
    const int R = shape_.rows, C = shape_.cols, L = levels_, h = honest_level();
    if (err_.size() != static_cast<std::size_t>(R) * C * L) throw std::logic_error("error pool: the field is not complete");
    // Squared ratios at the honest level, and which values have one; summed over the neighbourhood by a
    // box sum along the columns and then the (periodic) rows.
    std::vector<double> q(static_cast<std::size_t>(R) * C, 0.0), w(q.size(), 0.0);
    for (std::size_t v = 0; v < q.size(); ++v) {
        const double e0 = err_[v * L];
        if (e0 > 0) {
            const double r = err_[v * L + static_cast<std::size_t>(h)] / e0;
            q[v] = r * r;
            w[v] = 1;
        }
    }
    const int hc = shape_.half_cols < 0 ? C : shape_.half_cols, hr = shape_.half_rows < 0 ? R : shape_.half_rows;
    auto box = [&](const std::vector<double>& x) {
        std::vector<double> cols(x.size(), 0.0), out(x.size(), 0.0);
        for (int r = 0; r < R; ++r)
            for (int c = 0; c < C; ++c) {
                double s = 0;
                for (int d = std::max(0, c - hc); d <= std::min(C - 1, c + hc); ++d) s += x[static_cast<std::size_t>(r * C + d)];
                cols[static_cast<std::size_t>(r * C + c)] = s;
            }
        const int span = std::min(2 * hr + 1, R); // rows in the periodic neighbourhood, each once
        for (int r = 0; r < R; ++r)
            for (int c = 0; c < C; ++c) {
                double s = 0;
                for (int k = 0; k < span; ++k) s += cols[static_cast<std::size_t>(((r - hr + k) % R + R) % R * C + c)];
                out[static_cast<std::size_t>(r * C + c)] = s;
            }
        return out;
    };
    const std::vector<double> Q = box(q), W = box(w);
    std::vector<double> out(q.size(), 0.0);
    for (std::size_t v = 0; v < q.size(); ++v)
        if (w[v] > 0) out[v] = h == 0 ? err_[v * L] : err_[v * L] * std::sqrt(Q[v] / W[v]);
    return out;
}

double ErrorPool::within_runs() const {
    double s = 1.0;
    for (int l = 1; l < merged_; ++l) s = std::max(s, ratio(l));
    return s;
}

bool ErrorPool::plateau(double tolerance) const {
    if (merged_ < 3) return false;
    return ratio(merged_ - 1) <= (1.0 + tolerance) * ratio(merged_ - 2);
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
