#include "continuum/profile_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace granshock::continuum {

ProfileSampler::ProfileSampler(const Scene& scene, const Semidiscretization& sd)
    : scene_(scene), sd_(sd), P_(scene.sampling.phases), Z_(scene.sampling.bins()), F_(scene.sampling.fine_phases),
      bw_(scene.sampling.bin_width) {
    const std::size_t PZ = static_cast<std::size_t>(P_) * Z_;
    mass_.assign(PZ, 0.0);
    mom_.assign(PZ, 0.0);
    heat_.assign(PZ, 0.0);
    spin_.assign(PZ, 0.0);
    zcm_.assign(P_, 0.0);
    ke_.assign(P_, 0.0);
    re_.assign(P_, 0.0);
    phase_count_.assign(P_, 0);
    pressure_.assign(F_, 0.0);
}

void ProfileSampler::add_phase(int k, double t, const double* U) {
    const double base = scene_.drive.plate_z(t) + 0.5; // lab height of the wall (centre-contact plane)
    const double vp = scene_.drive.plate_v(t);
    const std::size_t row = static_cast<std::size_t>(k) * Z_;
    double m = 0, mz = 0, ke = 0, re = 0;
    for (int i = 0; i < sd_.cells(); ++i) {
        const Primitive q = sd_.primitive(U, i);
        const double wl = q.w + vp; // lab-frame velocity
        const double dz = sd_.width(i);
        const double z0 = base + sd_.face(i), z1 = base + sd_.face(i + 1);
        m += q.n * dz;
        mz += q.n * dz * 0.5 * (z0 + z1);
        ke += dz * q.n * (0.5 * wl * wl + 1.5 * q.T);
        re += dz * 1.5 * q.n * q.Theta;
        if (z0 >= Z_ * bw_) continue;
        const int b0 = std::max(0, static_cast<int>(std::floor(z0 / bw_)));
        const int b1 = std::min(Z_ - 1, static_cast<int>(std::floor(z1 / bw_)));
        for (int b = b0; b <= b1; ++b) {
            const double ov = std::min(z1, (b + 1) * bw_) - std::max(z0, b * bw_);
            if (ov <= 0.0) continue;
            const double mass = q.n * ov;
            mass_[row + b] += mass;
            mom_[row + b] += mass * wl;
            heat_[row + b] += mass * q.T;
            spin_[row + b] += mass * q.Theta;
        }
    }
    zcm_[k] += mz / m;
    ke_[k] += ke;
    re_[k] += re;
    ++phase_count_[k];
}

void ProfileSampler::add_pressure(int b, double weight, double stress) { pressure_[b] += weight * stress; }

void ProfileSampler::fill(Profile& p) const {
    p.phase = phase_grid(P_);
    p.z = z_grid(scene_);
    p.phase_fine = fine_phase_grid(F_);
    p.nu = Field2(P_, Z_);
    p.T = Field2(P_, Z_);
    p.w = Field2(P_, Z_);
    const bool rot = sd_.has_rotation();
    if (rot) p.Theta = Field2(P_, Z_);
    p.z_cm.assign(P_, 0.0);
    p.kinetic_energy.assign(P_, 0.0);
    if (rot) p.rotational_energy.assign(P_, 0.0);
    for (int k = 0; k < P_; ++k) {
        const int c = std::max(phase_count_[k], 1);
        for (int b = 0; b < Z_; ++b) {
            const std::size_t idx = static_cast<std::size_t>(k) * Z_ + b;
            const double m = mass_[idx];
            p.nu(k, b) = std::numbers::pi / 6.0 * m / (bw_ * c);
            p.T(k, b) = m > 0 ? heat_[idx] / m : 0.0;
            p.w(k, b) = m > 0 ? mom_[idx] / m : 0.0;
            if (rot) p.Theta(k, b) = m > 0 ? spin_[idx] / m : 0.0;
        }
        p.z_cm[k] = zcm_[k] / c;
        p.kinetic_energy[k] = ke_[k] / c;
        if (rot) p.rotational_energy[k] = re_[k] / c;
    }
    p.plate_pressure.assign(F_, 0.0);
    for (int b = 0; b < F_; ++b) p.plate_pressure[b] = pressure_[b] / std::max(cycles_, 1);
}

} // namespace granshock::continuum
