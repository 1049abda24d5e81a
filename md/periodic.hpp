#pragma once
// The minimum image across a periodic side: one definition for the collision rule, the checking mode
// and the initial placement.
namespace granshock::md {

// The nearest periodic image of d, a difference of two coordinates that lie in [0, L) (positions stay
// in their cells), so |d| < L and at most one period is added or taken away. Bit for bit the same as
// d - L nearbyint(d / L) except where d / L rounds to exactly +-1/2, where the two images are equally
// near; no contact (|d| <= 1 + 1e-9 < L / 2, since a periodic side is >= 3) and no neighbour test
// (the other image is as far) can tell them apart. Two compares where nearbyint is a library call (the
// baseline x86-64 has no rounding instruction, and the call spilled the collision's registers).
inline double min_image(double d, double L) {
    const double h = 0.5 * L;
    return d > h ? d - L : (d < -h ? d + L : d);
}

} // namespace granshock::md
