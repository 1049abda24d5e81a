#include "shock/diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <fmt/format.h>

#include "shock/errors.hpp"
#include "shock/scene.hpp"
#include "shock/sound_speed.hpp"

namespace granshock::shock {

namespace {

constexpr double nan = nan_value;

double wrap01(double x) {
    x -= std::floor(x);
    return x >= 1.0 ? 0.0 : x;
}
// Signed circular difference a - b of two phases, in [-0.5, 0.5).
double circ_diff(double a, double b) { return wrap01(a - b + 0.5) - 0.5; }

// What one evaluation of the searched diagnostics needs: the fields (possibly a resampled replica) and
// the plate motion. Kept apart from Profile so that replicas copy only what changes.
struct Fields {
    const std::vector<double>* phase;
    const std::vector<double>* z;
    std::vector<double> nu, T, w; // [P x Z]; w may be empty
    std::vector<double> pressure; // [F]
    const std::vector<double>* phase_fine;
};

struct Searched {
    ImpactResult impact;
    FrontTrack front;
    double U_lab = nan, U_plate = nan, se_lab = nan, se_plate = nan;
    double w_ahead = nan, c_ahead = nan, mach = nan;
    double peak_T = nan, peak_z = nan, peak_phase = nan;
    std::vector<std::string> notes;
};

struct LineFit { double slope = nan, se = nan; };
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
    LineFit f;
    const std::size_t n = x.size();
    if (n < 2) return f;
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < n; ++i) { mx += x[i]; my += y[i]; }
    mx /= static_cast<double>(n);
    my /= static_cast<double>(n);
    double sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < n; ++i) { sxx += (x[i] - mx) * (x[i] - mx); sxy += (x[i] - mx) * (y[i] - my); }
    if (!(sxx > 0)) return f;
    f.slope = sxy / sxx;
    if (n >= 3) {
        double ss = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const double r = y[i] - my - f.slope * (x[i] - mx);
            ss += r * r;
        }
        f.se = std::sqrt(ss / static_cast<double>(n - 2) / sxx);
    }
    return f;
}

// Height below which `fraction` of sum(nu dz) lies, bins taken as cells around their centres.
double mass_quantile(const double* nu, const std::vector<double>& z, double fraction) {
    const std::size_t Z = z.size();
    double total = 0;
    for (std::size_t i = 0; i < Z; ++i) if (nu[i] > 0) total += nu[i];
    if (!(total > 0)) return nan;
    const double target = fraction * total;
    double acc = 0;
    for (std::size_t i = 0; i < Z; ++i) {
        const double m = nu[i] > 0 ? nu[i] : 0.0;
        if (acc + m >= target && m > 0) {
            const double lo = i > 0 ? 0.5 * (z[i - 1] + z[i]) : z[i] - 0.5 * (Z > 1 ? z[1] - z[0] : 1.0);
            const double hi = i + 1 < Z ? 0.5 * (z[i] + z[i + 1]) : z[i] + 0.5 * (Z > 1 ? z[Z - 1] - z[Z - 2] : 1.0);
            return lo + (hi - lo) * (target - acc) / m;
        }
        acc += m;
    }
    return z[Z - 1];
}

} // namespace

const char* to_string(FrontField f) { return f == FrontField::T ? "T" : "nu"; }

ImpactResult find_impact(const std::vector<double>& ph, const std::vector<double>& p, const DiagnosticOptions& opt) {
    ImpactResult r;
    const std::size_t F = ph.size();
    if (F < 3 || p.size() != F) {
        r.note = fmt::format("impact: the plate-pressure curve has {} values on {} fine phases (need >= 3)", p.size(), F);
        return r;
    }
    double pmax = -HUGE_VAL;
    for (double v : p) {
        if (!std::isfinite(v)) {
            r.note = "impact: the plate-pressure curve holds non-finite values";
            return r;
        }
        pmax = std::max(pmax, v);
    }
    r.pressure_max = pmax;
    if (!(pmax > 0)) {
        r.note = "impact: the plate pressure is never positive";
        return r;
    }
    // The flight: the longest circular run of near-zero pressure. Walk twice around so that a run
    // crossing ft = 1 -> 0 is seen whole; a run cannot exceed F (not all bins can be low, pmax is not).
    const double low = opt.flight_fraction * pmax;
    std::size_t best_len = 0, best_end = 0, len = 0;
    for (std::size_t k = 0; k < 2 * F; ++k) {
        const std::size_t j = k % F;
        len = p[j] < low ? len + 1 : 0;
        if (len > best_len && len <= F) { best_len = len; best_end = j; }
    }
    if (best_len == 0) {
        r.note = fmt::format("impact: the plate pressure never falls below {:g} of its maximum: the layer never "
                             "leaves the plate (no flight)", opt.flight_fraction);
        return r;
    }
    const std::size_t best_begin = (best_end + F - (best_len - 1)) % F;
    r.flight_begin = ph[best_begin];
    r.flight_end = ph[best_end];
    // The first upward crossing of the threshold after the flight, interpolated between the bracketing bins.
    const double th = opt.impact_fraction * pmax;
    for (std::size_t s = 1; s <= F; ++s) {
        const std::size_t j = (best_end + s) % F;
        if (p[j] >= th) {
            const std::size_t i = (j + F - 1) % F;
            double dphi = ph[j] - ph[i];
            if (dphi <= 0) dphi += 1.0; // the crossing straddles ft = 1 -> 0
            const double frac = (th - p[i]) / (p[j] - p[i]);
            r.phase = wrap01(ph[i] + frac * dphi);
            r.found = true;
            return r;
        }
    }
    r.note = "impact: no crossing of the impact threshold after the flight";
    return r;
}

namespace {

struct Context {
    const Profile* prof;
    const Drive* drive;
    const DiagnosticOptions* opt;
    bool front_on_T;
};

Searched searched_diagnostics(const Context& cx, const Fields& F) {
    Searched out;
    const DiagnosticOptions& opt = *cx.opt;
    const std::vector<double>& ph = *F.phase;
    const std::vector<double>& z = *F.z;
    const std::size_t P = ph.size(), Z = z.size();
    const double f = cx.drive->frequency;
    const std::vector<double>& field = cx.front_on_T ? F.T : F.nu;

    // The layer top at every phase (the front search and the peak both stay below it).
    std::vector<double> tops(P);
    for (std::size_t k = 0; k < P; ++k) tops[k] = mass_quantile(&F.nu[k * Z], z, opt.top_mass_fraction);

    // ---- peak temperature inside the layer
    for (std::size_t k = 0; k < P; ++k)
        for (std::size_t i = 0; i < Z; ++i) {
            const double nu = F.nu[k * Z + i], T = F.T[k * Z + i];
            if (nu >= opt.nu_layer && z[i] <= tops[k] && std::isfinite(T) && !(T <= out.peak_T)) {
                out.peak_T = T;
                out.peak_z = z[i];
                out.peak_phase = ph[k];
            }
        }
    if (std::isnan(out.peak_T))
        out.notes.push_back(fmt::format("peak T: no bin with nu >= {:g} below the layer top", opt.nu_layer));

    // ---- impact
    out.impact = find_impact(*F.phase_fine, F.pressure, opt);
    if (!out.impact.found) {
        out.notes.push_back(out.impact.note);
        out.notes.push_back("front: not tracked (no impact phase)");
        return out;
    }
    const double phi_i = out.impact.phase;

    // ---- the front, phase by phase from the impact on
    std::vector<std::size_t> order(P);
    for (std::size_t k = 0; k < P; ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return wrap01(ph[a] - phi_i) < wrap01(ph[b] - phi_i);
    });
    FrontTrack& tr = out.front;
    double prev_h = -HUGE_VAL, best_strength = 0;
    tr.stop_reason = "the cycle ended";
    for (std::size_t k : order) {
        const double t = (phi_i + wrap01(ph[k] - phi_i)) / f;
        const double zp = cx.drive->plate_z(t);
        const double* nu = &F.nu[k * Z];
        const double* fv = &field[k * Z];
        const double top = tops[k];
        auto in_layer = [&](std::size_t i) { return nu[i] >= opt.nu_layer && std::isfinite(fv[i]) && z[i] <= top; };
        std::vector<double> grad(Z, nan);
        std::size_t best = Z;
        for (std::size_t i = 1; i + 1 < Z; ++i) {
            if (!(in_layer(i - 1) && in_layer(i) && in_layer(i + 1))) continue;
            if (z[i] - zp < prev_h - opt.back_tolerance) continue;
            grad[i] = -(fv[i + 1] - fv[i - 1]) / (z[i + 1] - z[i - 1]);
            if (best == Z || grad[i] > grad[best]) best = i;
        }
        if (best == Z || !(grad[best] > 0)) {
            tr.stop_reason = fmt::format("no falling {} gradient inside the layer at ft = {:.4f}", to_string(opt.front_field), ph[k]);
            break;
        }
        if (grad[best] < opt.min_strength_fraction * best_strength) {
            tr.stop_reason = fmt::format("the front dissolved at ft = {:.4f} (strength {:.3g} < {:g} x {:.3g})", ph[k],
                                         grad[best], opt.min_strength_fraction, best_strength);
            break;
        }
        // Sub-bin position: the vertex of a parabola through the logarithms of the three gradient values
        // around the maximum (exact for a Gaussian peak; on a tanh front's sech^2 it errs by < 1% of a bin
        // for widths >= 1.5 bins, about 3x better than a parabola through the values themselves, which is
        // the fallback when a neighbour is not positive).
        double zf = z[best];
        if (best >= 1 && best + 1 < Z && std::isfinite(grad[best - 1]) && std::isfinite(grad[best + 1])) {
            const bool logs = grad[best - 1] > 0 && grad[best + 1] > 0;
            auto val = [&](std::size_t i) { return logs ? std::log(grad[i]) : grad[i]; };
            const double gm = val(best - 1), g0v = val(best), gp = val(best + 1);
            const double den = gm - 2 * g0v + gp;
            if (den < 0) {
                const double d = std::clamp(0.5 * (gm - gp) / den, -0.5, 0.5);
                zf += d * (d > 0 ? z[best + 1] - z[best] : z[best] - z[best - 1]);
            }
        }
        if (!(zf + opt.ahead_offset + opt.ahead_window <= top)) {
            tr.stop_reason = fmt::format("the front left the layer at ft = {:.4f} (front {:.2f}, layer top {:.2f})", ph[k],
                                         zf, top);
            break;
        }
        // The material ahead.
        const double lo = zf + opt.ahead_offset, hi = lo + opt.ahead_window;
        double sn = 0, snT = 0, snw = 0, sT = 0, sw = 0;
        std::size_t cnt = 0;
        auto take = [&](std::size_t i) {
            const double n = std::max(nu[i], 0.0);
            sn += n;
            ++cnt;
            const double T = F.T[k * Z + i];
            if (std::isfinite(T)) { snT += n * T; sT += n; }
            if (!F.w.empty() && std::isfinite(F.w[k * Z + i])) { snw += n * F.w[k * Z + i]; sw += n; }
        };
        for (std::size_t i = 0; i < Z; ++i) if (z[i] >= lo && z[i] <= hi) take(i);
        if (cnt == 0) {
            std::size_t near = 0;
            for (std::size_t i = 1; i < Z; ++i) if (std::abs(z[i] - 0.5 * (lo + hi)) < std::abs(z[near] - 0.5 * (lo + hi))) near = i;
            take(near);
        }
        const double nu_a = sn / static_cast<double>(cnt);
        const double T_a = sT > 0 ? snT / sT : nan;
        const double w_a = sw > 0 ? snw / sw - cx.drive->plate_v(t) : nan;
        best_strength = std::max(best_strength, grad[best]);
        prev_h = zf - zp;
        tr.index.push_back(k);
        tr.phase.push_back(ph[k]);
        tr.time.push_back(t);
        tr.height.push_back(zf);
        tr.height_above_plate.push_back(zf - zp);
        tr.strength.push_back(grad[best]);
        tr.layer_top.push_back(top);
        tr.nu_ahead.push_back(nu_a);
        tr.T_ahead.push_back(T_a);
        tr.w_ahead_plate.push_back(w_a);
        tr.sound_speed_ahead.push_back(sound_speed(nu_a, T_a));
    }
    const std::size_t n = tr.index.size();
    if (n < 2) {
        out.notes.push_back(fmt::format("front: tracked at {} phase(s) only, no speed ({})", n, tr.stop_reason));
        tr.mach.assign(n, nan);
        return out;
    }
    const LineFit lab = fit_line(tr.time, tr.height), pl = fit_line(tr.time, tr.height_above_plate);
    out.U_lab = lab.slope;
    out.se_lab = lab.se;
    out.U_plate = pl.slope;
    out.se_plate = pl.se;
    double sm = 0, sw = 0, sc = 0;
    std::size_t nm = 0;
    for (std::size_t j = 0; j < n; ++j) {
        const double c = tr.sound_speed_ahead[j], w = tr.w_ahead_plate[j];
        const double M = (out.U_plate - w) / c;
        tr.mach.push_back(M);
        if (std::isfinite(M)) { sm += M; sw += w; sc += c; ++nm; }
    }
    if (nm > 0) {
        out.mach = sm / static_cast<double>(nm);
        out.w_ahead = sw / static_cast<double>(nm);
        out.c_ahead = sc / static_cast<double>(nm);
    } else {
        out.notes.push_back(F.w.empty() ? "Mach number: the profile has no velocity field w"
                                        : "Mach number: no tracked phase has a finite state ahead of the front");
    }
    return out;
}

double sd_of(const std::vector<double>& v) {
    double m = 0;
    std::size_t n = 0;
    for (double x : v) if (std::isfinite(x)) { m += x; ++n; }
    if (n < 2) return nan;
    m /= static_cast<double>(n);
    double s = 0;
    for (double x : v) if (std::isfinite(x)) s += (x - m) * (x - m);
    return std::sqrt(s / static_cast<double>(n - 1));
}

bool has_errors(const Field2& e, const Field2& f) { return !e.empty() && e.v.size() == f.v.size(); }

// The point estimates of the searched diagnostics into the result (their errors come later).
void take_searched(const Searched& s, ShockDiagnostics& d) {
    d.impact = s.impact;
    d.impact_phase.value = s.impact.phase;
    d.front = s.front;
    d.front_speed_lab.value = s.U_lab;
    d.front_speed_plate.value = s.U_plate;
    d.front_speed_lab_fit_se = s.se_lab;
    d.front_speed_plate_fit_se = s.se_plate;
    d.w_ahead_plate.value = s.w_ahead;
    d.sound_speed_ahead.value = s.c_ahead;
    d.mach.value = s.mach;
    d.peak_T.value = s.peak_T;
    d.peak_T_z.value = s.peak_z;
    d.peak_T_phase.value = s.peak_phase;
    d.notes = s.notes;
    d.front.height_err.assign(d.front.index.size(), nan);
}

// The profile holds what the diagnostics read: phases, at least 3 increasing z bins, nu and T, and
// optional w and errors of the grids' shape. InputError names what is wrong.
void check_diagnosable(const Profile& p) {
    const std::size_t P = p.P(), Z = p.Z();
    if (P == 0 || Z < 3) throw InputError(fmt::format("shock diagnostics: the profile has {} phases and {} z bins (need >= 1 and >= 3)", P, Z));
    auto check_field = [&](const Field2& f, const char* name, bool required) {
        if (f.empty()) {
            if (required) throw InputError(fmt::format("shock diagnostics: the profile has no /{}", name));
            return;
        }
        if (f.P != P || f.Z != Z || f.v.size() != P * Z)
            throw InputError(fmt::format("shock diagnostics: /{} has shape {}x{}, the grids are {}x{}", name, f.P, f.Z, P, Z));
    };
    check_field(p.nu, "nu", true);
    check_field(p.T, "T", true);
    check_field(p.w, "w", false);
    check_field(p.nu_err, "nu_err", false);
    check_field(p.T_err, "T_err", false);
    check_field(p.w_err, "w_err", false);
    for (std::size_t i = 1; i < Z; ++i)
        if (!(p.z[i] > p.z[i - 1])) throw InputError("shock diagnostics: the z grid is not increasing");
}

// Centre of mass and spread of nu over z at every phase, with linear error propagation from nu_err
// (independent bins).
void centre_of_mass(const Profile& p, ShockDiagnostics& d) {
    const std::size_t P = p.P(), Z = p.Z();
    const bool nu_err = has_errors(p.nu_err, p.nu);
    d.z_cm.assign(P, nan);
    d.spread.assign(P, nan);
    if (nu_err) { d.z_cm_err.assign(P, nan); d.spread_err.assign(P, nan); }
    for (std::size_t k = 0; k < P; ++k) {
        double m = 0, m1 = 0, m2 = 0;
        for (std::size_t i = 0; i < Z; ++i) {
            const double nu = p.nu(k, i);
            if (!std::isfinite(nu)) continue;
            m += nu; m1 += nu * p.z[i]; m2 += nu * p.z[i] * p.z[i];
        }
        if (!(m > 0)) continue;
        const double zc = m1 / m, var = std::max(m2 / m - zc * zc, 0.0), sp = std::sqrt(var);
        d.z_cm[k] = zc;
        d.spread[k] = sp;
        if (nu_err) {
            // d zc / d nu_i = (z_i - zc) / m;  d sp / d nu_i = ((z_i - zc)^2 - sp^2) / (2 sp m).
            double e1 = 0, e2 = 0;
            for (std::size_t i = 0; i < Z; ++i) {
                const double e = p.nu_err(k, i);
                if (!std::isfinite(e) || !std::isfinite(p.nu(k, i))) continue;
                const double dz = p.z[i] - zc;
                e1 += (dz / m) * (dz / m) * e * e;
                if (sp > 0) {
                    const double g = (dz * dz - var) / (2 * sp * m);
                    e2 += g * g * e * e;
                }
            }
            d.z_cm_err[k] = std::sqrt(e1);
            d.spread_err[k] = sp > 0 ? std::sqrt(e2) : nan;
        }
    }

}

// The searched diagnostics' errors by resampling: `opt.replicas` copies of the profile, each value drawn
// from a normal distribution with its standard error, searched again; the error is the spread over them.
void resampled_errors(const Profile& p, const DiagnosticOptions& opt, const Context& cx, const Fields& base,
                      const Searched& s, ShockDiagnostics& d) {
    const std::size_t P = p.P();
    const bool nu_err = has_errors(p.nu_err, p.nu);
    const bool T_err = has_errors(p.T_err, p.T), w_err = !p.w.empty() && has_errors(p.w_err, p.w);
    const bool p_err = !p.plate_pressure_err.empty() && p.plate_pressure_err.size() == p.plate_pressure.size();
    const bool any_err = nu_err || T_err || w_err || p_err;
    if (any_err && opt.replicas >= 2) {
        std::mt19937_64 rng(opt.seed);
        std::normal_distribution<double> gauss(0.0, 1.0);
        const std::size_t R = static_cast<std::size_t>(opt.replicas);
        std::vector<double> r_imp, r_Ul, r_Up, r_M, r_w, r_c, r_pk, r_pz, r_pp;
        std::vector<std::vector<double>> r_h(P); // front height by phase index
        auto perturb = [&](std::vector<double>& v, const std::vector<double>& e, double lo, double hi) {
            for (std::size_t i = 0; i < v.size(); ++i) {
                if (!std::isfinite(v[i]) || !std::isfinite(e[i])) continue;
                v[i] = std::clamp(v[i] + e[i] * gauss(rng), lo, hi);
            }
        };
        for (std::size_t r = 0; r < R; ++r) {
            Fields f = base;
            if (nu_err) perturb(f.nu, p.nu_err.v, 0.0, std::nextafter(physics::nu_max, 0.0));
            if (T_err) perturb(f.T, p.T_err.v, 0.0, HUGE_VAL);
            if (w_err) perturb(f.w, p.w_err.v, -HUGE_VAL, HUGE_VAL);
            if (p_err) perturb(f.pressure, p.plate_pressure_err, -HUGE_VAL, HUGE_VAL);
            const Searched q = searched_diagnostics(cx, f);
            // Phases are circular: collect the impact as a deviation from the point estimate.
            r_imp.push_back(q.impact.found && s.impact.found ? circ_diff(q.impact.phase, s.impact.phase) : nan);
            r_Ul.push_back(q.U_lab);
            r_Up.push_back(q.U_plate);
            r_M.push_back(q.mach);
            r_w.push_back(q.w_ahead);
            r_c.push_back(q.c_ahead);
            r_pk.push_back(q.peak_T);
            r_pz.push_back(q.peak_z);
            r_pp.push_back(std::isfinite(q.peak_phase) ? circ_diff(q.peak_phase, s.peak_phase) : nan);
            for (std::size_t j = 0; j < q.front.index.size(); ++j) r_h[q.front.index[j]].push_back(q.front.height[j]);
        }
        if (p_err) d.impact_phase.err = sd_of(r_imp);
        d.front_speed_lab.err = sd_of(r_Ul);
        d.front_speed_plate.err = sd_of(r_Up);
        d.mach.err = sd_of(r_M);
        d.w_ahead_plate.err = sd_of(r_w);
        d.sound_speed_ahead.err = sd_of(r_c);
        d.peak_T.err = sd_of(r_pk);
        d.peak_T_z.err = sd_of(r_pz);
        d.peak_T_phase.err = sd_of(r_pp);
        for (std::size_t j = 0; j < d.front.index.size(); ++j) d.front.height_err[j] = sd_of(r_h[d.front.index[j]]);
        d.error_method = fmt::format(
            "resampling: {} replicas of the profile, each value drawn from a normal distribution with its standard "
            "error (independent values, seed {}, nu clamped to [0, 0.65), T to >= 0), the searched diagnostics "
            "recomputed, error = standard deviation over the replicas; speeds and the Mach number take the larger of "
            "that and the least-squares error from the fit residuals; centre of mass and spread by linear "
            "propagation (independent bins)",
            R, opt.seed);
    } else if (any_err) {
        d.error_method = "resampling disabled (replicas < 2): speeds and the Mach number carry the least-squares "
                         "error from the fit residuals, centre of mass and spread linear propagation, the rest none";
    } else {
        d.error_method = "no error bars in the input: speeds and the Mach number carry the least-squares error from "
                         "the fit residuals, everything else has no error";
    }
}

// The fits' own least-squares errors are a floor of the speeds' and the Mach number's errors.
void fit_error_floors(const Searched& s, ShockDiagnostics& d) {
    auto at_least = [](Estimate& e, double se) {
        if (std::isfinite(se) && !(e.err >= se)) e.err = se;
    };
    at_least(d.front_speed_lab, s.se_lab);
    at_least(d.front_speed_plate, s.se_plate);
    if (std::isfinite(s.c_ahead) && s.c_ahead > 0) at_least(d.mach, s.se_plate / s.c_ahead);
}

} // namespace

ShockDiagnostics diagnose(const Profile& p, const DiagnosticOptions& opt) {
    check_diagnosable(p);
    const Scene scene = parse_scene(p.scene, "the profile's scene");

    ShockDiagnostics d;
    d.frequency = scene.drive.frequency;
    d.front_definition = fmt::format(
        "height of the maximum of -d{0}/dz (centred differences, sub-bin refinement by a parabola through the logarithms) inside the layer "
        "(nu >= {1:g}, below the height holding {2:g} of the mass), from the impact until the material-ahead window "
        "[z_f + {3:g}, z_f + {3:g} + {4:g}] leaves the layer or the front weakens below {5:g} of its strength",
        to_string(opt.front_field), opt.nu_layer, opt.top_mass_fraction, opt.ahead_offset, opt.ahead_window, opt.min_strength_fraction);

    const Context cx{&p, &scene.drive, &opt, opt.front_field == FrontField::T};
    const Fields base{&p.phase, &p.z, p.nu.v, p.T.v, p.w.v, p.plate_pressure, &p.phase_fine};
    const Searched s = searched_diagnostics(cx, base);
    take_searched(s, d);
    centre_of_mass(p, d);
    resampled_errors(p, opt, cx, base, s, d);
    fit_error_floors(s, d);
    if (!p.nu_err.empty() && !has_errors(p.nu_err, p.nu)) d.notes.push_back("nu_err does not match nu: ignored");
    return d;
}

} // namespace granshock::shock
