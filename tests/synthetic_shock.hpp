#pragma once
// A synthetic, MD-like or continuum-like profile of a shocked layer with known answers, shared by the
// shock-diagnostics, metrics and report tests. Not physics: a layer of fixed shape sits on a "bottom"
// (the plate, or in `ballistic` mode the trajectory of a completely inelastic ball thrown by the plate);
// from the impact on, a tanh front of width W runs up through it at a known speed U in the plate frame,
// with known states behind and ahead; behind it the layer relaxes back (density, temperature) over the
// rest of the cycle. The plate pressure is zero in the flight and rises linearly at the impact, so the
// 10% crossing is known exactly.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "shock/profile.hpp"
#include "shock/scene.hpp"

namespace granshock::testing {

struct ToyShock {
    std::string scene_name = "shock-frictionless";
    std::vector<std::pair<std::string, std::string>> overrides; // --set style, e.g. {"sampling.phases", "80"}
    bool ballistic = false;     // layer bottom follows an inelastic ball in the flight (impact then derived)
    double ramp_start = 0.30;   // phase where the pressure starts to rise (ignored when ballistic)
    double flight_begin = 0.80; // phase where the near-zero pressure starts (ignored when ballistic)
    double ramp = 0.1;          // phase length of the linear pressure rise
    double p_peak = 100.0;      // its top: the cycle maximum
    double U = 8.0;             // front speed in the plate frame
    double h0 = 1.5;            // front height above the bottom at the impact
    double W = 0.4;             // front half-width
    double nu_behind = 0.45, nu_ahead = 0.30;
    double T_behind = 4.0, T_ahead = 0.1;
    double w_rel = -2.0;        // velocity of the material ahead relative to the bottom
    double h_top = 20.0, top_width = 1.0, T_atmosphere = 2.0;
    double tau_relax = 3.0;     // relaxation time of the state behind the front
    double nu_scale = 1.0, T_scale = 1.0; // multiply the fields (to build pairs with known differences)
    bool md_like = false;       // error bars, noise, empty bins (nu = 0, T = NaN) in the vacuum
    double noise = 1.0;         // noise in units of the error bars (md_like); 0: exact values with error bars
    std::uint64_t seed = 7;

    // Filled by make_toy_profile: the constructed answers.
    double impact_phase = 0, impact_time = 0;
};

// Completely inelastic ball on the plate: take-off where the plate's acceleration is -g, landing where the
// free-flight parabola meets the plate again. Times in [0, 2 periods).
inline void inelastic_ball(const Drive& d, double& t_off, double& t_land) {
    const double w = d.omega();
    t_off = std::acos(-1.0 / d.gamma) / w;
    const double z0 = d.plate_z(t_off), v0 = d.plate_v(t_off);
    auto gap = [&](double t) { const double s = t - t_off; return z0 + v0 * s - 0.5 * s * s - d.plate_z(t); };
    const double dt = d.period() / 4000.0;
    double a = t_off + dt;
    while (gap(a + dt) > 0 && a < t_off + 2 * d.period()) a += dt;
    double b = a + dt;
    for (int it = 0; it < 100; ++it) {
        const double m = 0.5 * (a + b);
        (gap(m) > 0 ? a : b) = m;
    }
    t_land = 0.5 * (a + b);
}

inline Profile make_toy_profile(ToyShock& toy) {
    const Scene s = load_scene(toy.scene_name, toy.overrides);
    const Drive& d = s.drive;
    const double f = d.frequency, period = d.period();
    Profile p;
    p.engine = toy.md_like ? "md" : "continuum";
    p.scene = effective_toml(s);
    p.scene_source = s.source;
    p.granshock_version = "test";
    p.phase = phase_grid(s.sampling.phases);
    p.z = z_grid(s);
    p.phase_fine = fine_phase_grid(s.sampling.fine_phases);
    const std::size_t P = p.P(), Z = p.Z(), F = p.phase_fine.size();

    double t_off = 0, t_land = 0;
    double ramp_start = toy.ramp_start, flight_begin = toy.flight_begin;
    if (toy.ballistic) {
        inelastic_ball(d, t_off, t_land);
        flight_begin = std::fmod(t_off * f, 1.0);
        ramp_start = std::fmod(t_land * f, 1.0);
        // The rise and its plateau must fit into the contact before the next take-off.
        const double contact = flight_begin - ramp_start + (flight_begin < ramp_start ? 1.0 : 0.0);
        toy.ramp = std::min(toy.ramp, 0.4 * contact);
    }
    toy.impact_phase = std::fmod(ramp_start + 0.1 * toy.ramp, 1.0);
    toy.impact_time = toy.impact_phase / f;
    auto wrap = [](double x) { x -= std::floor(x); return x; };

    // The layer's bottom (lab z of the plane where centres touch) and its velocity.
    auto bottom = [&](double t, double& v) {
        if (toy.ballistic) {
            const double tc = wrap((t - t_off) / period) * period + t_off; // time since take-off, this cycle
            if (tc < t_land) {
                const double sft = tc - t_off;
                v = d.plate_v(t_off) - sft;
                return d.plate_z(t_off) + d.plate_v(t_off) * sft - 0.5 * sft * sft + 0.5;
            }
        }
        v = d.plate_v(t);
        return d.plate_z(t) + 0.5;
    };

    p.nu = Field2(P, Z);
    p.T = Field2(P, Z);
    p.w = Field2(P, Z);
    std::mt19937_64 rng(toy.seed);
    std::normal_distribution<double> gauss(0.0, 1.0);
    if (toy.md_like) { p.nu_err = Field2(P, Z); p.T_err = Field2(P, Z); p.w_err = Field2(P, Z); }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t k = 0; k < P; ++k) {
        const double t = p.phase[k] / f;
        const double tau = wrap((t - toy.impact_time) / period) * period; // time since the impact
        const double hf = toy.h0 + toy.U * tau;
        const double relax = std::exp(-tau / toy.tau_relax);
        const double nu_b = toy.nu_ahead + (toy.nu_behind - toy.nu_ahead) * relax;
        const double T_b = toy.T_ahead + (toy.T_behind - toy.T_ahead) * relax;
        double vb = 0;
        const double zb = bottom(t, vb);
        for (std::size_t i = 0; i < Z; ++i) {
            const double h = p.z[i] - zb + 0.5; // height above the plate surface (centres touch at h = 0.5)
            const double S = 0.5 * (1.0 - std::tanh((h - hf) / toy.W)); // 1 behind the front, 0 ahead
            const double top = 0.5 * (1.0 - std::tanh((h - toy.h_top) / toy.top_width));
            double nu = (toy.nu_ahead + (nu_b - toy.nu_ahead) * S) * top * toy.nu_scale;
            double T = (toy.T_ahead + (T_b - toy.T_ahead) * S + toy.T_atmosphere * (1.0 - top)) * toy.T_scale;
            double w = vb + toy.w_rel * (1.0 - S) * std::min(1.0, relax * 4.0);
            if (h < 0.5) { nu = 0.0; T = nan; w = nan; }
            if (toy.md_like) {
                if (nu < 1e-4) { nu = 0.0; T = nan; w = nan; }
                const double enu = nu > 0 ? 0.004 + 0.03 * nu : 0.0;
                const double eT = nu > 0 ? 0.03 * T + 0.01 : nan;
                const double ew = nu > 0 ? 0.05 + 0.02 * std::abs(w) : nan;
                if (nu > 0) {
                    nu = std::max(0.0, nu + toy.noise * enu * gauss(rng));
                    T = std::max(0.0, T + toy.noise * eT * gauss(rng));
                    w = w + toy.noise * ew * gauss(rng);
                }
                p.nu_err(k, i) = enu;
                p.T_err(k, i) = eT;
                p.w_err(k, i) = ew;
            } else if (h < 0.5 || nu < 1e-6) {
                nu = 1e-6; // the continuum's vacuum floor
                T = toy.T_ahead * toy.T_scale;
                w = vb;
            }
            p.nu(k, i) = nu;
            p.T(k, i) = T;
            p.w(k, i) = w;
        }
    }
    // The plate pressure: zero in the flight, linear rise over `ramp`, a short plateau, then the larger of a decaying
    // impact peak and the weight of the layer carried by the plate, H (1 + Gamma cos wt).
    p.plate_pressure.assign(F, 0.0);
    const double H = s.depth();
    for (std::size_t j = 0; j < F; ++j) {
        const double ph = p.phase_fine[j];
        const double since_ramp = wrap(ph - ramp_start);
        const double flight_len = wrap(ramp_start - flight_begin);
        if (wrap(ph - flight_begin) < flight_len) { p.plate_pressure[j] = 0.0; continue; }
        if (since_ramp <= toy.ramp) { p.plate_pressure[j] = toy.p_peak * since_ramp / toy.ramp; continue; }
        // Held at the peak for 0.02 so that the sampled maximum is exactly p_peak.
        const double support = std::max(0.0, H * (1.0 + d.gamma * std::cos(2 * std::numbers::pi * ph)));
        const double after = std::max(0.0, since_ramp - toy.ramp - 0.02);
        p.plate_pressure[j] = std::max(support, toy.p_peak * std::exp(-after / 0.05));
    }
    if (toy.md_like) {
        p.plate_pressure_err.assign(F, 0.0);
        for (std::size_t j = 0; j < F; ++j) {
            const double e = 0.2 + 0.02 * p.plate_pressure[j];
            p.plate_pressure_err[j] = e;
            if (p.plate_pressure[j] > 0) p.plate_pressure[j] += toy.noise * e * gauss(rng);
        }
    }
    // Centre of mass from the density (the engines measure it from the grains directly).
    p.z_cm.assign(P, 0.0);
    for (std::size_t k = 0; k < P; ++k) {
        double m = 0, m1 = 0;
        for (std::size_t i = 0; i < Z; ++i) { m += p.nu(k, i); m1 += p.nu(k, i) * p.z[i]; }
        p.z_cm[k] = m1 / m;
    }
    if (toy.md_like) {
        p.z_cm_err.assign(P, 0.05);
        p.stats["collisions_per_grain_per_cycle_gg"] = 310.0;
        p.stats["collisions_per_grain_per_cycle_gp"] = 4.2;
        p.stats["rot_to_trans_ke"] = s.frictionless() ? 0.0 : 0.31;
        p.stats["energy_balance_residual"] = 3e-13;
        p.stats["wall_seconds"] = 840.0;
        p.stats["collisions_per_second"] = 6.1e6;
        p.stats_text["md_path"] = s.frictionless() ? "frictionless" : "frictional";
    } else {
        p.stats["solver_steps"] = 12000;
        p.stats["wall_seconds"] = 35.0;
        p.stats["mass_relative_drift"] = 1e-12;
        p.stats_text["integrator"] = "synthetic";
    }
    return p;
}

} // namespace granshock::testing
