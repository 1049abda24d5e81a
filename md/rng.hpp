#pragma once
// A fixed, portable random number generator for the MD engine's initial state. The standard
// library's engines are portable but its distributions are not (libstdc++ and libc++ map the same
// engine output to different numbers), so the engine uses only these: xoshiro256** (Blackman and
// Vigna 2018) seeded through splitmix64, and uniform doubles built from the top 53 bits.
#include <cstdint>

namespace granshock::md {

// splitmix64: turns one 64-bit seed into a well-mixed stream; used to fill xoshiro's state and to
// derive independent seeds (replica r of seed s gets splitmix of s and r).
constexpr std::uint64_t splitmix64(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

class Rng {
public:
    explicit Rng(std::uint64_t seed) {
        std::uint64_t sm = seed;
        for (auto& w : s_) w = splitmix64(sm);
    }
    std::uint64_t next() {
        const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
        const std::uint64_t t = s_[1] << 17;
        s_[2] ^= s_[0];
        s_[3] ^= s_[1];
        s_[1] ^= s_[2];
        s_[0] ^= s_[3];
        s_[2] ^= t;
        s_[3] = rotl(s_[3], 45);
        return result;
    }
    // Uniform on [0, 1): the top 53 bits scaled by 2^-53, exact in binary64 on every platform.
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
    double uniform(double a, double b) { return a + (b - a) * uniform(); }

private:
    static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
    std::uint64_t s_[4];
};

} // namespace granshock::md
