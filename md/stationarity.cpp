#include "md/stationarity.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace granshock::md {

std::size_t mser_truncation(const std::vector<double>& x) {
    const std::size_t n = x.size();
    if (n < 2) return 0;
    std::size_t best = 0;
    double best_v = std::numeric_limits<double>::infinity();
    for (std::size_t d = 0; d <= n / 2; ++d) {
        const double m = static_cast<double>(n - d);
        // Two passes (mean, then the centred sum of squares), not a running sum of squares: that would lose
        // the spread of a series whose mean is far larger than its fluctuations (collision counts ~10^6).
        // O(n^2) over at most n/2 truncations: milliseconds for thousands of cycles, once per run.
        double mean = 0;
        for (std::size_t i = d; i < n; ++i) mean += x[i];
        mean /= m;
        double ss = 0;
        for (std::size_t i = d; i < n; ++i) ss += (x[i] - mean) * (x[i] - mean);
        const double v = ss / (m * m);
        if (v < best_v) {
            best_v = v;
            best = d;
        }
    }
    return best;
}

double trend_t(const std::vector<double>& x, int blocks) {
    const std::size_t n = x.size();
    if (blocks < 3 || n < static_cast<std::size_t>(blocks))
        throw std::invalid_argument("trend_t: needs at least 3 blocks and one value per block");
    const auto J = static_cast<std::size_t>(blocks);
    std::vector<double> sum(J, 0.0), tsum(J, 0.0), cnt(J, 0.0);
    for (std::size_t c = 0; c < n; ++c) {
        const std::size_t j = c * J / n;
        sum[j] += x[c];
        tsum[j] += static_cast<double>(c);
        cnt[j] += 1;
    }
    double tm = 0, ym = 0;
    for (std::size_t j = 0; j < J; ++j) {
        sum[j] /= cnt[j];
        tsum[j] /= cnt[j];
        tm += tsum[j];
        ym += sum[j];
    }
    tm /= static_cast<double>(J);
    ym /= static_cast<double>(J);
    double stt = 0, sty = 0;
    for (std::size_t j = 0; j < J; ++j) {
        stt += (tsum[j] - tm) * (tsum[j] - tm);
        sty += (tsum[j] - tm) * (sum[j] - ym);
    }
    const double slope = sty / stt;
    double rss = 0;
    for (std::size_t j = 0; j < J; ++j) {
        const double r = sum[j] - ym - slope * (tsum[j] - tm);
        rss += r * r;
    }
    const double se = std::sqrt(rss / static_cast<double>(J - 2) / stt);
    if (slope == 0) return 0.0;
    if (!(se > 0)) return slope > 0 ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
    return slope / se;
}

void add_stationarity(Profile& out, int grains) {
    if (out.series.empty()) return;
    const std::size_t first = static_cast<std::size_t>(out.series_first_averaged_cycle);
    auto replica_mean = [&](const char* name, double scale) {
        const Field2& f = out.series.at(name).v;
        std::vector<double> x;
        for (std::size_t c = first; c < f.Z; ++c) {
            double s = 0;
            for (std::size_t k = 0; k < f.P; ++k) s += f(k, c);
            x.push_back(scale * s / static_cast<double>(f.P));
        }
        return x;
    };
    struct Tested {
        const char* key;   // the stats names' suffix
        const char* label; // in the evidence text
        std::vector<double> x;
    };
    // A grain-grain collision involves two grains: per grain it counts twice (as the profile's rate).
    const Tested tested[] = {{"z_cm", "z_cm at phase 0", replica_mean("z_cm", 1.0)},
                             {"collision_rate_gg", "grain-grain collisions per grain", replica_mean("collisions_gg", 2.0 / grains)}};
    const std::size_t n = tested[0].x.size();
    auto& st = out.stats;
    if (n < static_cast<std::size_t>(min_cycles)) {
        st["stationary"] = 0;
        out.stats_text["stationarity_evidence"] =
            fmt::format("not tested: {} averaged cycle{}, the tests need at least {}", n, n == 1 ? "" : "s", min_cycles);
        return;
    }
    bool ok = true;
    std::string evidence;
    for (const Tested& t : tested) {
        const std::size_t d = mser_truncation(t.x);
        const double tt = trend_t(t.x, trend_blocks);
        const bool mser_ok = static_cast<double>(d) <= mser_fraction_limit * static_cast<double>(n);
        const bool trend_ok = std::abs(tt) <= trend_t_limit;
        ok = ok && mser_ok && trend_ok;
        st[std::string("stationarity_mser_") + t.key] = static_cast<double>(d);
        st[std::string("stationarity_trend_t_") + t.key] = tt;
        evidence += fmt::format("{}{}: MSER truncation {} of {} averaged cycles ({}), trend t = {:.2f} over {} blocks ({})",
                                evidence.empty() ? "" : "; ", t.label, d, n, mser_ok ? "ok" : "a transient",
                                tt, trend_blocks, trend_ok ? "ok" : "a trend");
    }
    evidence += fmt::format(". Criteria: MSER truncation <= {:g} n, |t| <= {:g} (two-sided 1 %, {} degrees of freedom); "
                            "on the mean over replicas", mser_fraction_limit, trend_t_limit, trend_blocks - 2);
    st["stationary"] = ok ? 1 : 0;
    out.stats_text["stationarity_evidence"] = evidence;
}

} // namespace granshock::md
