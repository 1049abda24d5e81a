#include "md/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "md/periodic.hpp"

namespace granshock::md {

InitialState random_layer(const EngineConfig& c, Rng& rng) {
    if (!c.plate) throw std::invalid_argument("random_layer: needs the plate scene");
    const int N = c.grains;
    const double x0 = c.wall_x ? 0.5 : 0.0, x1 = c.wall_x ? c.lx - 0.5 : c.lx;
    const double y0 = c.wall_y ? 0.5 : 0.0, y1 = c.wall_y ? c.ly - 0.5 : c.ly;
    const double area = c.lx * c.ly;
    const double zlo = 0.5 + 1e-6; // the plate is at z_p = 0 at t = 0
    double ztop = zlo + N * (3.14159265358979323846 / 6.0) / (0.25 * area) + 1.0;
    const double dmin2 = (1.0 + 1e-6) * (1.0 + 1e-6);

    // A coarse hash grid (cells of 1, periodic where the box is) for the overlap test.
    const int gx = std::max(1, static_cast<int>(c.lx)), gy = std::max(1, static_cast<int>(c.ly));
    const double hx = c.lx / gx, hy = c.ly / gy;
    std::vector<std::vector<int>> grid;
    int gz = 0;
    InitialState s;
    s.r.reserve(static_cast<std::size_t>(N));
    auto rebuild = [&](int new_gz) {
        gz = new_gz;
        grid.assign(static_cast<std::size_t>(gx * gy * gz), {});
        for (int k = 0; k < static_cast<int>(s.r.size()); ++k) {
            const Vec3& p = s.r[static_cast<std::size_t>(k)];
            const int ix = std::min(gx - 1, static_cast<int>(p.x / hx)), iy = std::min(gy - 1, static_cast<int>(p.y / hy));
            const int iz = std::min(gz - 1, static_cast<int>(p.z));
            grid[static_cast<std::size_t>((iz * gy + iy) * gx + ix)].push_back(k);
        }
    };
    rebuild(static_cast<int>(ztop) + 2);
    auto fits = [&](const Vec3& p) {
        const int ix = std::min(gx - 1, static_cast<int>(p.x / hx)), iy = std::min(gy - 1, static_cast<int>(p.y / hy));
        const int iz = std::min(gz - 1, static_cast<int>(p.z));
        for (int dz = -1; dz <= 1; ++dz) {
            const int jz = iz + dz;
            if (jz < 0 || jz >= gz) continue;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int jx = (ix + dx + gx) % gx, jy = (iy + dy + gy) % gy;
                    for (int k : grid[static_cast<std::size_t>((jz * gy + jy) * gx + jx)]) {
                        Vec3 d = p - s.r[static_cast<std::size_t>(k)];
                        if (!c.wall_x) d.x = min_image(d.x, c.lx);
                        if (!c.wall_y) d.y = min_image(d.y, c.ly);
                        if (norm2(d) < dmin2) return false;
                    }
                }
        }
        return true;
    };
    for (int n = 0; n < N; ++n) {
        int tries = 0;
        for (;;) {
            Vec3 p{rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(zlo, ztop)};
            if (!c.wall_x && p.x >= c.lx) p.x = 0;
            if (!c.wall_y && p.y >= c.ly) p.y = 0;
            if (fits(p)) {
                s.r.push_back(p);
                const int ix = std::min(gx - 1, static_cast<int>(p.x / hx)), iy = std::min(gy - 1, static_cast<int>(p.y / hy));
                const int iz = std::min(gz - 1, static_cast<int>(p.z));
                grid[static_cast<std::size_t>((iz * gy + iy) * gx + ix)].push_back(n);
                break;
            }
            if (++tries == 2000) { // the slab is getting full: make it taller
                tries = 0;
                ztop += 1.0;
                rebuild(static_cast<int>(ztop) + 2);
            }
        }
    }
    s.v.resize(static_cast<std::size_t>(N));
    for (auto& v : s.v) v = {rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)};
    return s;
}

InitialState cube_lattice(const EngineConfig& c, Rng& rng, double T) {
    if (!c.periodic_z) throw std::invalid_argument("cube_lattice: needs the periodic cube");
    const int N = c.grains;
    int m = 1;
    while (4LL * m * m * m < N) ++m;
    const double a = c.lx / m;
    if (a / std::sqrt(2.0) <= 1.0 + 1e-9)
        throw std::invalid_argument("cube_lattice: volume fraction too high for an overlap-free FCC start with " +
                                    std::to_string(N) + " spheres");
    static const double basis[4][3] = {{0.25, 0.25, 0.25}, {0.75, 0.75, 0.25}, {0.75, 0.25, 0.75}, {0.25, 0.75, 0.75}};
    InitialState s;
    for (int iz = 0; iz < m && static_cast<int>(s.r.size()) < N; ++iz)
        for (int iy = 0; iy < m && static_cast<int>(s.r.size()) < N; ++iy)
            for (int ix = 0; ix < m && static_cast<int>(s.r.size()) < N; ++ix)
                for (const auto& b : basis) {
                    if (static_cast<int>(s.r.size()) == N) break;
                    s.r.push_back({(ix + b[0]) * a, (iy + b[1]) * a, (iz + b[2]) * a});
                }
    // Gaussian velocities by Box-Muller from the portable uniforms.
    s.v.resize(static_cast<std::size_t>(N));
    auto gauss = [&]() {
        double u1 = rng.uniform();
        while (u1 <= 0) u1 = rng.uniform();
        const double u2 = rng.uniform();
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
    };
    Vec3 mean{};
    for (auto& v : s.v) {
        v = {gauss(), gauss(), gauss()};
        mean += v;
    }
    mean *= 1.0 / N;
    double ke = 0;
    for (auto& v : s.v) {
        v -= mean;
        ke += norm2(v);
    }
    const double scale = N > 1 ? std::sqrt(3.0 * T * N / ke) : 0.0;
    for (auto& v : s.v) v *= scale;
    return s;
}

} // namespace granshock::md
