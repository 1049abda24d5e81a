// docs/physics.md, "Patterns": the envelope's definition.
#include "md/envelope.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace granshock::md {

namespace {
std::int64_t now_ticks() { return std::chrono::steady_clock::now().time_since_epoch().count(); }
double ticks_to_seconds(std::int64_t t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::duration(t)).count();
}
int wrap(int i, int n) { return ((i % n) + n) % n; }
} // namespace

EnvelopeGrid envelope_grid(const Scene& s) {
    EnvelopeGrid g;
    g.lx = s.lx;
    g.ly = s.ly;
    g.nx = std::max(1, static_cast<int>(std::lround(s.lx)));
    g.ny = s.ly < quasi_2d_width ? 1 : std::max(1, static_cast<int>(std::lround(s.ly)));
    g.nodes = static_cast<int>(std::ceil(s.sampling.z_max / g.dz)) + 1;
    return g;
}

EnvelopeRecorder::EnvelopeRecorder(const EnvelopeGrid& g, int grains, int first, int count)
    : g_(g), grains_(grains), first_(first), count_(count) {
    if (g.nx < 1 || g.ny < 1 || g.nodes < 2 || !(g.lx > 0) || !(g.ly > 0) || !(g.dz > 0) || grains < 0 || first < 0 || count < 0)
        throw std::invalid_argument("envelope: a grid of at least one column and two nodes, and counts >= 0");
    const std::size_t C = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny), N = static_cast<std::size_t>(grains);
    start_.assign(C + 1, 0);
    fill_.assign(C, 0);
    x_.resize(N);
    y_.resize(N);
    z_.resize(N);
    nu_.resize(static_cast<std::size_t>(g.nodes));
    h_.reserve(C * static_cast<std::size_t>(count));
}

int EnvelopeRecorder::column_of(const Vec3& r) const {
    const int ix = wrap(static_cast<int>(std::floor(r.x / g_.lx * g_.nx)), g_.nx);
    const int iy = wrap(static_cast<int>(std::floor(r.y / g_.ly * g_.ny)), g_.ny);
    return ix * g_.ny + iy;
}

void EnvelopeRecorder::begin() {
    t0_ = now_ticks();
    std::fill(start_.begin(), start_.end(), 0);
}

void EnvelopeRecorder::place_start() {
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    std::copy(start_.begin(), start_.end() - 1, fill_.begin());
}

void EnvelopeRecorder::place(const Vec3& r) {
    const auto k = static_cast<std::size_t>(fill_[static_cast<std::size_t>(column_of(r))]++);
    x_[k] = static_cast<float>(r.x);
    y_[k] = static_cast<float>(r.y);
    z_[k] = static_cast<float>(r.z);
}

double EnvelopeRecorder::surface(const double* nu, int nodes, double dz, double threshold) {
    int j = 0;
    while (j < nodes && nu[j] < threshold) ++j;
    if (j == nodes) return 0.0; // no dense stretch at all
    while (j + 1 < nodes && nu[j + 1] >= threshold) ++j;
    if (j + 1 == nodes) return (nodes - 1) * dz;
    return j * dz + dz * (nu[j] - threshold) / (nu[j] - nu[j + 1]);
}

// Column (ix, iy)'s coarse-grained volume fraction: every grain of this and the neighbouring columns
// with its cloud-in-cell weight to this column's centre (linear in the minimum-image distance, zero
// one column away), spread over z by the tent max(0, 1 - |z - z_i|) of unit area.
double EnvelopeRecorder::column_height(int ix, int iy) {
    const double dx = g_.lx / g_.nx, dy = g_.ly / g_.ny;
    const double xc = (ix + 0.5) * dx, yc = (iy + 0.5) * dy;
    const double vol = std::numbers::pi / 6.0 / (dx * dy);
    std::fill(nu_.begin(), nu_.end(), 0.0);
    // Distinct neighbouring columns only: a grid of two columns has one neighbour, of one none.
    const int rx = g_.nx >= 3 ? 1 : 0, ry = g_.ny >= 3 ? 1 : 0;
    const int ex = g_.nx == 2 ? 1 : rx, ey = g_.ny == 2 ? 1 : ry;
    for (int a = -rx; a <= ex; ++a)
        for (int b = -ry; b <= ey; ++b) {
            const std::size_t c = static_cast<std::size_t>(wrap(ix + a, g_.nx) * g_.ny + wrap(iy + b, g_.ny));
            for (int k = start_[c]; k < start_[c + 1]; ++k) {
                const auto kk = static_cast<std::size_t>(k);
                double w = 1.0;
                if (g_.nx > 1) {
                    double d = std::abs(x_[kk] - xc);
                    d = std::min(d, g_.lx - d);
                    w *= std::max(0.0, 1.0 - d / dx);
                }
                if (g_.ny > 1) {
                    double d = std::abs(y_[kk] - yc);
                    d = std::min(d, g_.ly - d);
                    w *= std::max(0.0, 1.0 - d / dy);
                }
                if (w <= 0) continue;
                const double z = z_[kk];
                const int j0 = std::max(0, static_cast<int>(std::ceil((z - 1.0) / g_.dz)));
                const int j1 = std::min(g_.nodes - 1, static_cast<int>(std::floor((z + 1.0) / g_.dz)));
                for (int j = j0; j <= j1; ++j) nu_[static_cast<std::size_t>(j)] += vol * w * std::max(0.0, 1.0 - std::abs(j * g_.dz - z));
            }
        }
    return surface(nu_.data(), g_.nodes, g_.dz, g_.threshold);
}

void EnvelopeRecorder::finish(int cycle) {
    if (cycle != first_ + recorded_ || recorded_ >= count_)
        throw std::logic_error("envelope: cycle " + std::to_string(cycle) + " recorded out of order");
    for (int ix = 0; ix < g_.nx; ++ix)
        for (int iy = 0; iy < g_.ny; ++iy) {
            const double h = column_height(ix, iy);
            if (h == 0.0) ++empty_columns_;
            h_.push_back(h);
        }
    ++recorded_;
    seconds_ += ticks_to_seconds(now_ticks() - t0_);
}

EnvelopeSeries EnvelopeRecorder::series() const {
    EnvelopeSeries s;
    s.nx = g_.nx;
    s.ny = g_.ny;
    s.lx = g_.lx;
    s.ly = g_.ly;
    s.cycles = recorded_;
    s.h = h_;
    return s;
}

double EnvelopeRecorder::work_bytes_per_particle() const {
    const double b = 3.0 * sizeof(float) * static_cast<double>(x_.capacity()) +
                     sizeof(int) * static_cast<double>(start_.capacity() + fill_.capacity()) +
                     sizeof(double) * static_cast<double>(nu_.capacity());
    return grains_ > 0 ? b / grains_ : 0.0;
}

void EnvelopeRecorder::save(ByteWriter& w) const {
    w.put(static_cast<std::int32_t>(recorded_));
    w.put(static_cast<std::int64_t>(empty_columns_));
    w.put_vector(h_);
}

void EnvelopeRecorder::load(ByteReader& r) {
    const int n = r.get<std::int32_t>("envelope cycles");
    const auto empty = r.get<std::int64_t>("envelope empty columns");
    std::vector<double> h = r.get_vector<double>("envelope heights");
    const std::size_t C = static_cast<std::size_t>(g_.nx) * static_cast<std::size_t>(g_.ny);
    if (n < 0 || n > count_ || h.size() != C * static_cast<std::size_t>(n) || empty < 0 || empty > static_cast<std::int64_t>(h.size()))
        throw std::runtime_error("the envelope record does not fit this scene's grid and cycles");
    for (double v : h)
        if (!std::isfinite(v) || v < 0) throw std::runtime_error("the envelope record holds a height that is not finite and >= 0");
    recorded_ = n;
    empty_columns_ = static_cast<int>(empty);
    h_ = std::move(h);
    h_.reserve(C * static_cast<std::size_t>(count_));
}

} // namespace granshock::md
