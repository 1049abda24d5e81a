// Shock diagnostics on synthetic profiles with known answers: the sound speed against thermodynamics,
// the impact phase of constructed pressure curves (including wrap-around at ft = 1 -> 0), a travelling
// tanh front with known speed and Mach number, a known temperature peak, the centre of mass and spread of
// a slab, and the error estimates against independent propagation.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "shock/diagnostics.hpp"
#include "shock/errors.hpp"
#include "shock/scene.hpp"
#include "shock/sound_speed.hpp"
#include "synthetic_shock.hpp"

using namespace granshock;
using namespace granshock::shock;
using granshock::testing::ToyShock;
using granshock::testing::make_toy_profile;

namespace {

double circ(double a, double b) { double d = a - b; d -= std::round(d); return d; }

// ---- the equation of state ------------------------------------------------------------------------

TEST(ShockSoundSpeed, DiluteLimitIsFiveThirdsT) {
    EXPECT_NEAR(sound_speed(0.0, 2.0), std::sqrt(5.0 / 3.0 * 2.0), 1e-14);
    EXPECT_NEAR(sound_speed(1e-9, 0.7), std::sqrt(5.0 / 3.0 * 0.7), 1e-8);
}

TEST(ShockSoundSpeed, ClosedFormOfG0) {
    const double nu = 0.3, x = std::pow(nu / 0.65, 4.0 * 0.65 / 3.0);
    EXPECT_NEAR(g0(nu), 1.0 / (1.0 - x), 1e-14);
    EXPECT_NEAR(G(nu), nu / (1.0 - x), 1e-14);
    EXPECT_DOUBLE_EQ(g0(0.0), 1.0);
}

TEST(ShockSoundSpeed, DerivativeMatchesFiniteDifferences) {
    for (double nu : {0.01, 0.1, 0.3, 0.5, 0.6}) {
        const double h = 1e-6;
        const double fd = (G(nu + h) - G(nu - h)) / (2 * h);
        EXPECT_NEAR(dG_dnu(nu), fd, 1e-6 * std::abs(fd)) << "nu = " << nu;
    }
}

// Independent route: c^2 = (dp/dn)_T + (T/n^2)(dp/dT)_n^2 / c_v with p = n T (1 + 4G), c_v = 3/2, by
// numerical derivatives of p alone.
TEST(ShockSoundSpeed, MatchesThermodynamicIdentity) {
    auto pressure = [](double n, double T) { return n * T * (1.0 + 4.0 * G(std::numbers::pi * n / 6.0)); };
    for (double nu : {0.05, 0.2, 0.4, 0.55}) {
        for (double T : {0.1, 3.0}) {
            const double n = 6.0 * nu / std::numbers::pi, hn = 1e-6 * n, hT = 1e-6 * T;
            const double dpdn = (pressure(n + hn, T) - pressure(n - hn, T)) / (2 * hn);
            const double dpdT = (pressure(n, T + hT) - pressure(n, T - hT)) / (2 * hT);
            const double c2 = dpdn + T / (n * n) * dpdT * dpdT / 1.5;
            EXPECT_NEAR(sound_speed(nu, T), std::sqrt(c2), 1e-6 * std::sqrt(c2)) << nu << " " << T;
        }
    }
}

TEST(ShockSoundSpeed, OutsideTheDomainIsNaN) {
    EXPECT_TRUE(std::isnan(sound_speed(0.65, 1.0)));
    EXPECT_TRUE(std::isnan(sound_speed(-0.1, 1.0)));
    EXPECT_TRUE(std::isnan(sound_speed(0.3, -1.0)));
    EXPECT_TRUE(std::isnan(g0(0.7)));
}

// ---- the impact phase ------------------------------------------------------------------------------

// A curve on F bin-centred fine phases: zero on the circular interval [flight_begin, ramp_start), a linear
// rise over `ramp` to 100, held for 0.02, then 40 elsewhere; an optional short extra dip.
std::vector<double> pressure_curve(const std::vector<double>& ph, double flight_begin, double ramp_start, double ramp,
                                   double dip_begin = -1, double dip_len = 0) {
    auto wrap = [](double x) { return x - std::floor(x); };
    std::vector<double> p(ph.size());
    for (std::size_t j = 0; j < ph.size(); ++j) {
        const double x = ph[j];
        if (wrap(x - flight_begin) < wrap(ramp_start - flight_begin)) p[j] = 0.0;
        else if (wrap(x - ramp_start) <= ramp) p[j] = 100.0 * wrap(x - ramp_start) / ramp;
        else if (wrap(x - ramp_start) <= ramp + 0.02) p[j] = 100.0; // the sampled maximum is exactly 100
        else p[j] = 40.0;
        if (dip_begin >= 0 && wrap(x - dip_begin) < dip_len) p[j] = 0.0;
    }
    return p;
}

TEST(ShockImpact, LinearRiseGivesTheExactTenPercentCrossing) {
    const auto ph = fine_phase_grid(200);
    const auto p = pressure_curve(ph, 0.62, 0.30, 0.1);
    const ImpactResult r = find_impact(ph, p);
    ASSERT_TRUE(r.found) << r.note;
    EXPECT_NEAR(r.phase, 0.31, 1e-12);
    EXPECT_DOUBLE_EQ(r.pressure_max, 100.0);
    EXPECT_NEAR(r.flight_begin, 0.6225, 1e-12); // first and last fine bins of the zero run
    EXPECT_NEAR(r.flight_end, 0.2975, 1e-12);
}

TEST(ShockImpact, FlightAcrossPhaseZero) {
    const auto ph = fine_phase_grid(200);
    const auto p = pressure_curve(ph, 0.85, 0.05, 0.1); // flight 0.85 -> 1 -> 0.05
    const ImpactResult r = find_impact(ph, p);
    ASSERT_TRUE(r.found) << r.note;
    EXPECT_NEAR(r.phase, 0.06, 1e-12);
    EXPECT_NEAR(r.flight_begin, 0.8525, 1e-12);
    EXPECT_NEAR(r.flight_end, 0.0475, 1e-12);
}

TEST(ShockImpact, CrossingAcrossPhaseZero) {
    const auto ph = fine_phase_grid(200);
    const auto p = pressure_curve(ph, 0.6, 0.991, 0.1); // crossing at 1.001 -> 0.001, between 0.9975 and 0.0025
    const ImpactResult r = find_impact(ph, p);
    ASSERT_TRUE(r.found) << r.note;
    EXPECT_NEAR(circ(r.phase, 0.001), 0.0, 1e-12);
    EXPECT_GE(r.phase, 0.0);
    EXPECT_LT(r.phase, 1.0);
}

TEST(ShockImpact, TheLongestQuietIntervalIsTheFlight) {
    const auto ph = fine_phase_grid(200);
    // A short dip (0.1) during contact must not be taken for the flight (0.3).
    const auto p = pressure_curve(ph, 0.0, 0.30, 0.1, 0.6, 0.1);
    const ImpactResult r = find_impact(ph, p);
    ASSERT_TRUE(r.found);
    EXPECT_NEAR(r.phase, 0.31, 1e-12);
}

TEST(ShockImpact, NoFlightOrNoPressureIsReportedNotThrown) {
    const auto ph = fine_phase_grid(100);
    std::vector<double> p(ph.size());
    for (std::size_t j = 0; j < ph.size(); ++j) p[j] = 5.0 + std::cos(2 * std::numbers::pi * ph[j]);
    ImpactResult r = find_impact(ph, p);
    EXPECT_FALSE(r.found);
    EXPECT_NE(r.note.find("never leaves"), std::string::npos) << r.note;
    r = find_impact(ph, std::vector<double>(ph.size(), 0.0));
    EXPECT_FALSE(r.found);
    EXPECT_NE(r.note.find("never positive"), std::string::npos) << r.note;
    r = find_impact(ph, std::vector<double>(3, 1.0));
    EXPECT_FALSE(r.found);
}

// ---- the travelling front --------------------------------------------------------------------------

ToyShock exact_front() {
    ToyShock toy;
    toy.T_atmosphere = 0.0; // keep the state ahead exactly known up to the layer top
    toy.top_width = 0.25;
    return toy;
}

TEST(ShockFront, TanhFrontHasTheKnownSpeedAndMach) {
    ToyShock toy = exact_front();
    const Profile p = make_toy_profile(toy);
    DiagnosticOptions opt;
    opt.ahead_offset = 3.0;
    const ShockDiagnostics d = diagnose(p, opt);
    ASSERT_NEAR(d.impact_phase.value, 0.31, 1e-12);
    const Scene s = parse_scene(p.scene, "test");
    const double f = s.drive.frequency;
    EXPECT_DOUBLE_EQ(d.frequency, f);
    ASSERT_GE(d.front.index.size(), 5u) << d.front.stop_reason;
    // Every tracked height is the constructed one, h0 + U (t - t_impact), to 3% of a bin (W = 0.8 bins).
    for (std::size_t j = 0; j < d.front.index.size(); ++j) {
        const double tau = d.front.time[j] - 0.31 / f;
        EXPECT_GE(tau, 0.0);
        EXPECT_NEAR(d.front.time[j] * f - std::floor(d.front.time[j] * f + 1e-12), d.front.phase[j], 1e-12);
        EXPECT_NEAR(d.front.height_above_plate[j], toy.h0 + toy.U * tau, 0.015) << "phase " << d.front.phase[j];
        EXPECT_NEAR(d.front.height[j] - d.front.height_above_plate[j], s.drive.plate_z(d.front.time[j]), 1e-9);
    }
    EXPECT_NEAR(d.front_speed_plate.value, toy.U, 2e-3 * toy.U);
    // The lab-frame speed: least squares of (plate + front) over the same times, done here independently.
    {
        double mt = 0, mz = 0, sxx = 0, sxy = 0;
        const std::size_t n = d.front.time.size();
        std::vector<double> zt(n);
        for (std::size_t j = 0; j < n; ++j) {
            zt[j] = s.drive.plate_z(d.front.time[j]) + toy.h0 + toy.U * (d.front.time[j] - 0.31 / f);
            mt += d.front.time[j] / n;
            mz += zt[j] / n;
        }
        for (std::size_t j = 0; j < n; ++j) {
            sxx += (d.front.time[j] - mt) * (d.front.time[j] - mt);
            sxy += (d.front.time[j] - mt) * (zt[j] - mz);
        }
        EXPECT_NEAR(d.front_speed_lab.value, sxy / sxx, 0.01);
    }
    // The state ahead and the Mach number: relative speed U - w_rel over c(nu_ahead, T_ahead).
    const double c = sound_speed(toy.nu_ahead, toy.T_ahead);
    for (std::size_t j = 0; j < d.front.index.size(); ++j) {
        EXPECT_NEAR(d.front.nu_ahead[j], toy.nu_ahead, 1e-6);
        EXPECT_NEAR(d.front.T_ahead[j], toy.T_ahead, 1e-6);
        EXPECT_NEAR(d.front.w_ahead_plate[j], toy.w_rel, 1e-6);
    }
    EXPECT_NEAR(d.sound_speed_ahead.value, c, 1e-5 * c);
    EXPECT_NEAR(d.mach.value, (toy.U - toy.w_rel) / c, 3e-3 * (toy.U - toy.w_rel) / c);
    EXPECT_GT(d.mach.value, 5.0); // strongly supersonic: the cold layer ahead has a small sound speed
    // The tracking stopped because the front left the layer, before it reached the top.
    EXPECT_NE(d.front.stop_reason.find("left the layer"), std::string::npos) << d.front.stop_reason;
    for (std::size_t j = 0; j < d.front.index.size(); ++j)
        EXPECT_LE(d.front.height[j] + opt.ahead_offset + opt.ahead_window, d.front.layer_top[j]);
    // Exact data: no resampled errors; the fit error is tiny (sub-bin refinement residuals).
    EXPECT_TRUE(std::isnan(d.impact_phase.err));
    EXPECT_LT(d.front_speed_plate.err, 5e-3 * toy.U);
}

TEST(ShockFront, FrontThatWrapsPastPhaseZero) {
    ToyShock toy = exact_front();
    toy.ramp_start = 0.93;  // impact at 0.94: the tracked phases run 0.95, 0.975, 0, 0.025, ...
    toy.flight_begin = 0.5;
    const Profile p = make_toy_profile(toy);
    DiagnosticOptions opt;
    opt.ahead_offset = 3.0;
    const ShockDiagnostics d = diagnose(p, opt);
    ASSERT_NEAR(d.impact_phase.value, 0.94, 1e-12);
    ASSERT_GE(d.front.index.size(), 5u) << d.front.stop_reason;
    bool crossed = false;
    for (std::size_t j = 1; j < d.front.index.size(); ++j) {
        EXPECT_GT(d.front.time[j], d.front.time[j - 1]);
        if (d.front.phase[j] < d.front.phase[j - 1]) crossed = true;
    }
    EXPECT_TRUE(crossed);
    EXPECT_NEAR(d.front_speed_plate.value, toy.U, 2e-3 * toy.U);
}

TEST(ShockFront, SurfaceOfAHotAtmosphereIsNotTheFront) {
    ToyShock toy; // the default toy has a hot dilute atmosphere above the layer (T rising with z)
    toy.T_atmosphere = 5.0;
    const Profile p = make_toy_profile(toy);
    const ShockDiagnostics d = diagnose(p);
    ASSERT_GE(d.front.index.size(), 4u) << d.front.stop_reason;
    EXPECT_NEAR(d.front_speed_plate.value, toy.U, 5e-3 * toy.U);
    for (double h : d.front.height_above_plate) EXPECT_LT(h, toy.h_top - 3.0);
}

TEST(ShockFront, NoisyMdLikeFrontWithinItsErrors) {
    ToyShock toy = exact_front();
    toy.md_like = true;
    toy.seed = 11;
    const Profile p = make_toy_profile(toy);
    DiagnosticOptions opt;
    opt.ahead_offset = 3.0;
    const ShockDiagnostics d = diagnose(p, opt);
    ASSERT_GE(d.front.index.size(), 4u) << d.front.stop_reason;
    ASSERT_TRUE(std::isfinite(d.front_speed_plate.err));
    EXPECT_GT(d.front_speed_plate.err, 0.0);
    EXPECT_LT(d.front_speed_plate.err, 0.1 * toy.U);
    EXPECT_LT(std::abs(d.front_speed_plate.value - toy.U), 4.0 * d.front_speed_plate.err);
    const double M = (toy.U - toy.w_rel) / sound_speed(toy.nu_ahead, toy.T_ahead);
    ASSERT_TRUE(std::isfinite(d.mach.err));
    EXPECT_LT(std::abs(d.mach.value - M), 4.0 * d.mach.err);
    EXPECT_LT(d.mach.err, 0.2 * M);
    for (double e : d.front.height_err) EXPECT_TRUE(std::isfinite(e));
    EXPECT_NE(d.error_method.find("resampling"), std::string::npos);
    EXPECT_LT(std::abs(circ(d.impact_phase.value, toy.impact_phase)), 4.0 * d.impact_phase.err);
}

// The resampled impact-phase error against linear propagation through find_impact itself (finite
// differences with respect to every pressure value).
TEST(ShockImpact, ResampledErrorMatchesLinearPropagation) {
    ToyShock toy;
    toy.md_like = true;
    toy.noise = 0.0; // exact values, with error bars
    const Profile p = make_toy_profile(toy);
    DiagnosticOptions opt;
    opt.replicas = 400;
    const ShockDiagnostics d = diagnose(p, opt);
    ASSERT_TRUE(d.impact.found);
    double var = 0;
    std::vector<double> q = p.plate_pressure;
    for (std::size_t j = 0; j < q.size(); ++j) {
        const double h = 1e-4 * p.plate_pressure_err[j];
        const double x = q[j];
        q[j] = x + h;
        const double up = find_impact(p.phase_fine, q, opt).phase;
        q[j] = x - h;
        const double dn = find_impact(p.phase_fine, q, opt).phase;
        q[j] = x;
        const double deriv = circ(up, dn) / (2 * h);
        var += deriv * deriv * p.plate_pressure_err[j] * p.plate_pressure_err[j];
    }
    const double lin = std::sqrt(var);
    ASSERT_GT(lin, 0.0);
    EXPECT_NEAR(d.impact_phase.err, lin, 0.2 * lin); // 400 replicas: the sd is known to ~4%
}

// ---- peak temperature, centre of mass, spread ----------------------------------------------------

Profile slab_profile(std::size_t k_peak, std::size_t i_peak) {
    const Scene s = load_scene("shock-frictionless");
    Profile p;
    p.engine = "continuum";
    p.scene = effective_toml(s);
    p.phase = phase_grid(s.sampling.phases);
    p.z = z_grid(s);
    p.phase_fine = fine_phase_grid(s.sampling.fine_phases);
    p.plate_pressure.assign(p.phase_fine.size(), 1.0);
    const std::size_t P = p.P(), Z = p.Z();
    p.nu = Field2(P, Z, 0.0);
    p.T = Field2(P, Z, std::numeric_limits<double>::quiet_NaN());
    for (std::size_t k = 0; k < P; ++k) {
        // A slab of 20 bins starting at bin k (moves up by a bin per phase), and a dilute hot bin above.
        for (std::size_t i = k; i < k + 20; ++i) { p.nu(k, i) = 0.4; p.T(k, i) = 1.0; }
        p.nu(k, k + 30) = 0.01;
        p.T(k, k + 30) = 50.0;
    }
    p.T(k_peak, i_peak) = 7.0;
    return p;
}

TEST(ShockPeak, LargestTemperatureInsideTheLayer) {
    const Profile p = slab_profile(12, 25);
    const ShockDiagnostics d = diagnose(p);
    EXPECT_DOUBLE_EQ(d.peak_T.value, 7.0); // not the 50 of the dilute bin
    EXPECT_DOUBLE_EQ(d.peak_T_z.value, p.z[25]);
    EXPECT_DOUBLE_EQ(d.peak_T_phase.value, p.phase[12]);
    EXPECT_FALSE(d.impact.found); // constant pressure: no flight, noted, not thrown
    EXPECT_FALSE(d.notes.empty());
    EXPECT_TRUE(std::isnan(d.front_speed_plate.value));
}

TEST(ShockPeak, HotEdgeAboveTheLayerTopIsExcluded) {
    Profile p = slab_profile(12, 25);
    // A hot bin dense enough to count as layer, but at the edge above the height holding 95% of the mass.
    for (std::size_t k = 0; k < p.P(); ++k) { p.nu(k, k + 20) = 0.06; p.T(k, k + 20) = 30.0; }
    const ShockDiagnostics d = diagnose(p);
    EXPECT_DOUBLE_EQ(d.peak_T.value, 7.0);
    DiagnosticOptions all;
    all.top_mass_fraction = 1.0; // the whole profile counts: now the edge bin is the peak
    EXPECT_DOUBLE_EQ(diagnose(p, all).peak_T.value, 30.0);
}

TEST(ShockLayer, CentreOfMassAndSpreadOfASlab) {
    Profile p = slab_profile(0, 5);
    for (std::size_t k = 0; k < p.P(); ++k) p.nu(k, k + 30) = 0.0; // a clean slab
    const ShockDiagnostics d = diagnose(p);
    const double dz = p.bin_width();
    for (std::size_t k = 0; k < p.P(); ++k) {
        const double zc = 0.5 * (p.z[k] + p.z[k + 19]);
        EXPECT_NEAR(d.z_cm[k], zc, 1e-12);
        EXPECT_NEAR(d.spread[k], dz * std::sqrt((20.0 * 20.0 - 1.0) / 12.0), 1e-10); // discrete uniform
    }
    EXPECT_TRUE(d.z_cm_err.empty()); // no error bars in, none out
}

// Linear propagation of the centre-of-mass error against brute-force Monte Carlo done here.
TEST(ShockLayer, CentreOfMassErrorMatchesMonteCarlo) {
    ToyShock toy;
    toy.md_like = true;
    toy.noise = 0.0;
    const Profile p = make_toy_profile(toy);
    DiagnosticOptions opt;
    opt.replicas = 0;
    const ShockDiagnostics d = diagnose(p, opt);
    ASSERT_EQ(d.z_cm_err.size(), p.P());
    std::mt19937_64 rng(3);
    std::normal_distribution<double> g(0.0, 1.0);
    const std::size_t k = 17, Z = p.Z(), R = 4000;
    double s1 = 0, s2 = 0, q1 = 0, q2 = 0;
    for (std::size_t r = 0; r < R; ++r) {
        double m = 0, m1 = 0, m2 = 0;
        for (std::size_t i = 0; i < Z; ++i) {
            const double nu = p.nu(k, i) + p.nu_err(k, i) * g(rng);
            m += nu; m1 += nu * p.z[i]; m2 += nu * p.z[i] * p.z[i];
        }
        const double zc = m1 / m, sp = std::sqrt(m2 / m - zc * zc);
        s1 += zc; s2 += zc * zc; q1 += sp; q2 += sp * sp;
    }
    const double sd_zc = std::sqrt(s2 / R - (s1 / R) * (s1 / R)), sd_sp = std::sqrt(q2 / R - (q1 / R) * (q1 / R));
    EXPECT_NEAR(d.z_cm_err[k], sd_zc, 0.06 * sd_zc);
    EXPECT_NEAR(d.spread_err[k], sd_sp, 0.06 * sd_sp);
}

// ---- bad input ----------------------------------------------------------------------------------------

TEST(ShockDiagnostics, BadProfilesAreInputErrors) {
    ToyShock toy;
    Profile p = make_toy_profile(toy);
    Profile q = p;
    q.T = Field2();
    EXPECT_THROW(diagnose(q), InputError);
    q = p;
    q.nu = Field2(3, 3);
    EXPECT_THROW(diagnose(q), InputError);
    q = p;
    q.scene = "this is = not [a scene";
    EXPECT_THROW(diagnose(q), InputError);
    q = p;
    q.plate_pressure.clear(); // no pressure: diagnostics without an impact, not a crash
    const ShockDiagnostics d = diagnose(q);
    EXPECT_FALSE(d.impact.found);
    EXPECT_TRUE(std::isfinite(d.peak_T.value));
}

TEST(ShockFront, DensityFrontOptionTracksTheCompactionFront) {
    ToyShock toy = exact_front();
    toy.T_behind = toy.T_ahead; // no temperature jump at all: only the density marks the front
    const Profile p = make_toy_profile(toy);
    DiagnosticOptions opt;
    opt.ahead_offset = 3.0;
    opt.front_field = FrontField::nu;
    const ShockDiagnostics d = diagnose(p, opt);
    ASSERT_GE(d.front.index.size(), 4u) << d.front.stop_reason;
    EXPECT_NEAR(d.front_speed_plate.value, toy.U, 5e-3 * toy.U);
}

} // namespace
