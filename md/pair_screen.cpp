#include "md/pair_screen.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define GRANSHOCK_X86 1
// GCC 12's AVX intrinsics start from an "undefined" register, which the uninitialized-use warnings
// report inside the intrinsic headers.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

namespace granshock::md {

namespace {

// One candidate, scalar: the reference order of operations (see the header).
inline bool keep_one(const ScreenInput& in, int j, int s) {
    const double* q = in.rec + static_cast<std::size_t>(j) * 8;
    const double* ri = in.ref + 3 * static_cast<std::size_t>(s);
    const double g = in.g;
    const double dt = in.now - q[3];
    const double dx = ri[0] - (q[0] + q[4] * dt), dy = ri[1] - (q[1] + q[5] * dt),
                 dz = ri[2] - (q[2] + (q[6] - 0.5 * g * dt) * dt);
    const double ux = in.vx - q[4], uy = in.vy - q[5], uz = in.vz - (q[6] - g * dt);
    const double b = dx * ux + dy * uy + dz * uz;
    const double v2 = ux * ux + uy * uy + uz * uz;
    const double r2m1 = dx * dx + dy * dy + dz * dz - 1.0;
    const double tj = q[7] - in.now;
    return (b < 0) & (b * b * (1.0 + 1e-10) >= v2 * r2m1) & (r2m1 < -2.0 * b * in.best0) &
           (r2m1 - 1e-14 < -2.0 * b * tj * (1.0 + 1e-9)) & (j != in.self);
}

} // namespace

// Two candidates at a time in the two lanes of an SSE2 register, branch-free (whether a candidate is
// kept is a coin toss, and mispredictions cost more than the arithmetic). IEEE packed arithmetic
// rounds each lane exactly as the scalar instruction does.
std::size_t pair_screen_sse2(const ScreenInput& in, int* out_j, int* out_s) {
    std::size_t k = 0, ns = 0;
    const int* cj = in.cand;
    const int* cs = in.image;
#if defined(__SSE2__)
    const double* P = in.rec;
    const double* R = in.ref;
    const __m128d vnow = _mm_set1_pd(in.now), vg = _mm_set1_pd(in.g), vhg = _mm_set1_pd(0.5 * in.g);
    const __m128d vpx = _mm_set1_pd(in.vx), vpy = _mm_set1_pd(in.vy), vpz = _mm_set1_pd(in.vz);
    const __m128d one = _mm_set1_pd(1.0), zero = _mm_setzero_pd();
    const __m128d slack = _mm_set1_pd(1.0 + 1e-10), m2 = _mm_set1_pd(-2.0), vb0 = _mm_set1_pd(in.best0);
    const __m128d slackj = _mm_set1_pd(1.0 + 1e-9), margj = _mm_set1_pd(1e-14);
    for (; k + 2 <= in.n; k += 2) {
        const int j0 = cj[k], j1 = cj[k + 1];
        const int s0 = cs[k], s1 = cs[k + 1];
        const double* q0 = P + static_cast<std::size_t>(j0) * 8;
        const double* q1 = P + static_cast<std::size_t>(j1) * 8;
        const double* r0 = in.one_image ? R : R + 3 * s0;
        const double* r1 = in.one_image ? R : R + 3 * s1;
        const __m128d rx = _mm_set_pd(q1[0], q0[0]), ry = _mm_set_pd(q1[1], q0[1]), rz = _mm_set_pd(q1[2], q0[2]),
                      qt = _mm_set_pd(q1[3], q0[3]);
        const __m128d vx = _mm_set_pd(q1[4], q0[4]), vy = _mm_set_pd(q1[5], q0[5]), vz = _mm_set_pd(q1[6], q0[6]);
        const __m128d qn = _mm_set_pd(q1[7], q0[7]);
        const __m128d ix = _mm_set_pd(r1[0], r0[0]), iy = _mm_set_pd(r1[1], r0[1]), iz = _mm_set_pd(r1[2], r0[2]);
        const __m128d dt = _mm_sub_pd(vnow, qt);
        const __m128d dx = _mm_sub_pd(ix, _mm_add_pd(rx, _mm_mul_pd(vx, dt)));
        const __m128d dy = _mm_sub_pd(iy, _mm_add_pd(ry, _mm_mul_pd(vy, dt)));
        const __m128d dz = _mm_sub_pd(iz, _mm_add_pd(rz, _mm_mul_pd(_mm_sub_pd(vz, _mm_mul_pd(vhg, dt)), dt)));
        const __m128d ux = _mm_sub_pd(vpx, vx), uy = _mm_sub_pd(vpy, vy), uz = _mm_sub_pd(vpz, _mm_sub_pd(vz, _mm_mul_pd(vg, dt)));
        const __m128d b = _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, ux), _mm_mul_pd(dy, uy)), _mm_mul_pd(dz, uz));
        const __m128d v2 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(ux, ux), _mm_mul_pd(uy, uy)), _mm_mul_pd(uz, uz));
        const __m128d r2m1 = _mm_sub_pd(_mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz)), one);
        const __m128d limj = _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(m2, b), _mm_sub_pd(qn, vnow)), slackj);
        const __m128d keepv = _mm_and_pd(
            _mm_and_pd(_mm_and_pd(_mm_cmplt_pd(b, zero), _mm_cmpge_pd(_mm_mul_pd(_mm_mul_pd(b, b), slack), _mm_mul_pd(v2, r2m1))),
                       _mm_cmplt_pd(r2m1, _mm_mul_pd(_mm_mul_pd(m2, b), vb0))),
            _mm_cmplt_pd(_mm_sub_pd(r2m1, margj), limj));
        const int mask = _mm_movemask_pd(keepv);
        out_j[ns] = j0;
        out_s[ns] = s0;
        ns += static_cast<std::size_t>((mask & 1) & (j0 != in.self));
        out_j[ns] = j1;
        out_s[ns] = s1;
        ns += static_cast<std::size_t>(((mask >> 1) & 1) & (j1 != in.self));
    }
#endif
    for (; k < in.n; ++k) {
        out_j[ns] = cj[k];
        out_s[ns] = cs[k];
        ns += keep_one(in, cj[k], in.one_image ? 0 : cs[k]);
    }
    return ns;
}

#if defined(GRANSHOCK_X86)

namespace {

// The screen's arithmetic on one register of candidates, for any vector width: the reference order of
// operations, each product and sum rounded separately (no FMA: fp-contract=off on the callers).
#define GRANSHOCK_SCREEN_BODY(W, rx, ry, rz, qt, vx, vy, vz, ix, iy, iz, keep_expr)                                         \
    const auto dt = W##_sub_pd(vnow, qt);                                                                                    \
    const auto dx = W##_sub_pd(ix, W##_add_pd(rx, W##_mul_pd(vx, dt)));                                                      \
    const auto dy = W##_sub_pd(iy, W##_add_pd(ry, W##_mul_pd(vy, dt)));                                                      \
    const auto dz = W##_sub_pd(iz, W##_add_pd(rz, W##_mul_pd(W##_sub_pd(vz, W##_mul_pd(vhg, dt)), dt)));                     \
    const auto ux = W##_sub_pd(vpx, vx), uy = W##_sub_pd(vpy, vy), uz = W##_sub_pd(vpz, W##_sub_pd(vz, W##_mul_pd(vg, dt))); \
    const auto b = W##_add_pd(W##_add_pd(W##_mul_pd(dx, ux), W##_mul_pd(dy, uy)), W##_mul_pd(dz, uz));                       \
    const auto v2 = W##_add_pd(W##_add_pd(W##_mul_pd(ux, ux), W##_mul_pd(uy, uy)), W##_mul_pd(uz, uz));                      \
    const auto r2m1 = W##_sub_pd(W##_add_pd(W##_add_pd(W##_mul_pd(dx, dx), W##_mul_pd(dy, dy)), W##_mul_pd(dz, dz)), one);   \
    const auto bb = W##_mul_pd(W##_mul_pd(b, b), slack);                                                                      \
    const auto vr = W##_mul_pd(v2, r2m1);                                                                                    \
    const auto lim = W##_mul_pd(W##_mul_pd(m2, b), vb0);                                                                     \
    const auto r2m1j = W##_sub_pd(r2m1, margj);                                                                              \
    const auto limj = W##_mul_pd(W##_mul_pd(W##_mul_pd(m2, b), W##_sub_pd(qn, vnow)), slackj);                               \
    keep_expr

// Four candidates per AVX2 register. Each record is read as two 32-byte loads (r, t | v, next
// event time) and four of them are transposed into registers of x, y, z, t, v_x, v_y, v_z: contiguous
// loads and shuffles are cheaper than gathers. Survivors are appended branch-free, as in SSE2.
__attribute__((target("avx2"), optimize("fp-contract=off")))
std::size_t pair_screen_avx2(const ScreenInput& in, int* out_j, int* out_s) {
    std::size_t ns = 0;
    const int* cj = in.cand;
    const int* cs = in.image;
    const double* P = in.rec;
    const double* R = in.ref;
    const __m256d vnow = _mm256_set1_pd(in.now), vg = _mm256_set1_pd(in.g), vhg = _mm256_set1_pd(0.5 * in.g);
    const __m256d vpx = _mm256_set1_pd(in.vx), vpy = _mm256_set1_pd(in.vy), vpz = _mm256_set1_pd(in.vz);
    const __m256d one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
    const __m256d slack = _mm256_set1_pd(1.0 + 1e-10), m2 = _mm256_set1_pd(-2.0), vb0 = _mm256_set1_pd(in.best0);
    const __m256d slackj = _mm256_set1_pd(1.0 + 1e-9), margj = _mm256_set1_pd(1e-14);
    const __m256d r1x = _mm256_set1_pd(R[0]), r1y = _mm256_set1_pd(R[1]), r1z = _mm256_set1_pd(R[2]);
    for (std::size_t k = 0; k < in.n; k += 4) { // the arrays are padded with i past n, which is never kept
        const double* q0 = P + static_cast<std::size_t>(cj[k]) * 8;
        const double* q1 = P + static_cast<std::size_t>(cj[k + 1]) * 8;
        const double* q2 = P + static_cast<std::size_t>(cj[k + 2]) * 8;
        const double* q3 = P + static_cast<std::size_t>(cj[k + 3]) * 8;
        // 4x4 transposes: rows are candidates, columns the fields.
        const __m256d a0 = _mm256_loadu_pd(q0), a1 = _mm256_loadu_pd(q1), a2 = _mm256_loadu_pd(q2), a3 = _mm256_loadu_pd(q3);
        const __m256d c0 = _mm256_loadu_pd(q0 + 4), c1 = _mm256_loadu_pd(q1 + 4), c2 = _mm256_loadu_pd(q2 + 4),
                      c3 = _mm256_loadu_pd(q3 + 4);
        const __m256d a01l = _mm256_unpacklo_pd(a0, a1), a01h = _mm256_unpackhi_pd(a0, a1);
        const __m256d a23l = _mm256_unpacklo_pd(a2, a3), a23h = _mm256_unpackhi_pd(a2, a3);
        const __m256d c01l = _mm256_unpacklo_pd(c0, c1), c01h = _mm256_unpackhi_pd(c0, c1);
        const __m256d c23l = _mm256_unpacklo_pd(c2, c3), c23h = _mm256_unpackhi_pd(c2, c3);
        const __m256d rx = _mm256_permute2f128_pd(a01l, a23l, 0x20), rz = _mm256_permute2f128_pd(a01l, a23l, 0x31);
        const __m256d ry = _mm256_permute2f128_pd(a01h, a23h, 0x20), qt = _mm256_permute2f128_pd(a01h, a23h, 0x31);
        const __m256d vx = _mm256_permute2f128_pd(c01l, c23l, 0x20), vz = _mm256_permute2f128_pd(c01l, c23l, 0x31);
        const __m256d vy = _mm256_permute2f128_pd(c01h, c23h, 0x20), qn = _mm256_permute2f128_pd(c01h, c23h, 0x31);
        __m256d ix = r1x, iy = r1y, iz = r1z;
        if (!in.one_image) {
            const __m128i s = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cs + k));
            const __m128i s3 = _mm_add_epi32(s, _mm_slli_epi32(s, 1));
            ix = _mm256_i32gather_pd(R + 0, s3, 8);
            iy = _mm256_i32gather_pd(R + 1, s3, 8);
            iz = _mm256_i32gather_pd(R + 2, s3, 8);
        }
        GRANSHOCK_SCREEN_BODY(_mm256, rx, ry, rz, qt, vx, vy, vz, ix, iy, iz, ;)
        const __m256d keepv = _mm256_and_pd(
            _mm256_and_pd(_mm256_and_pd(_mm256_cmp_pd(b, zero, _CMP_LT_OQ), _mm256_cmp_pd(bb, vr, _CMP_GE_OQ)),
                          _mm256_cmp_pd(r2m1, lim, _CMP_LT_OQ)),
            _mm256_cmp_pd(r2m1j, limj, _CMP_LT_OQ));
        const __m128i j = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cj + k));
        const __m128i self = _mm_cmpeq_epi32(j, _mm_set1_epi32(in.self));
        int mask = _mm256_movemask_pd(keepv) & ~_mm_movemask_ps(_mm_castsi128_ps(self));
        for (int l = 0; l < 4; ++l) {
            out_j[ns] = cj[k + l];
            out_s[ns] = cs[k + l];
            ns += static_cast<std::size_t>(mask & 1);
            mask >>= 1;
        }
    }
    return ns;
}

// Eight candidates per AVX-512 register: each 64-byte record is one load, eight of them are
// transposed (three rounds of shuffles) into registers of x, y, z, t, v_x, v_y, v_z, and the
// survivors are packed with one compress per output array.
__attribute__((target("avx512f"), optimize("fp-contract=off")))
std::size_t pair_screen_avx512(const ScreenInput& in, int* out_j, int* out_s) {
    std::size_t ns = 0;
    const int* cj = in.cand;
    const int* cs = in.image;
    const double* P = in.rec;
    const double* R = in.ref;
    const __m512d vnow = _mm512_set1_pd(in.now), vg = _mm512_set1_pd(in.g), vhg = _mm512_set1_pd(0.5 * in.g);
    const __m512d vpx = _mm512_set1_pd(in.vx), vpy = _mm512_set1_pd(in.vy), vpz = _mm512_set1_pd(in.vz);
    const __m512d one = _mm512_set1_pd(1.0), zero = _mm512_setzero_pd();
    const __m512d slack = _mm512_set1_pd(1.0 + 1e-10), m2 = _mm512_set1_pd(-2.0), vb0 = _mm512_set1_pd(in.best0);
    const __m512d slackj = _mm512_set1_pd(1.0 + 1e-9), margj = _mm512_set1_pd(1e-14);
    const __m512d r1x = _mm512_set1_pd(R[0]), r1y = _mm512_set1_pd(R[1]), r1z = _mm512_set1_pd(R[2]);
    const __m512i self = _mm512_set1_epi32(in.self);
    // With periodic images, the eight reference points (one per image) as one register per axis: a
    // candidate's image then picks its own by a permute instead of a gather from memory.
    static_assert(max_images == 8, "the AVX-512 screen holds one reference point per image in one register");
    __m512d tabx = r1x, taby = r1y, tabz = r1z;
    if (!in.one_image) {
        tabx = _mm512_set_pd(R[21], R[18], R[15], R[12], R[9], R[6], R[3], R[0]);
        taby = _mm512_set_pd(R[22], R[19], R[16], R[13], R[10], R[7], R[4], R[1]);
        tabz = _mm512_set_pd(R[23], R[20], R[17], R[14], R[11], R[8], R[5], R[2]);
    }
    for (std::size_t k = 0; k < in.n; k += 8) { // padded with i past n, never kept
        const int* c = cj + k;
        const __m512d q0 = _mm512_loadu_pd(P + static_cast<std::size_t>(c[0]) * 8);
        const __m512d q1 = _mm512_loadu_pd(P + static_cast<std::size_t>(c[1]) * 8);
        const __m512d q2 = _mm512_loadu_pd(P + static_cast<std::size_t>(c[2]) * 8);
        const __m512d q3 = _mm512_loadu_pd(P + static_cast<std::size_t>(c[3]) * 8);
        const __m512d q4 = _mm512_loadu_pd(P + static_cast<std::size_t>(c[4]) * 8);
        const __m512d q5 = _mm512_loadu_pd(P + static_cast<std::size_t>(c[5]) * 8);
        const __m512d q6 = _mm512_loadu_pd(P + static_cast<std::size_t>(c[6]) * 8);
        const __m512d q7 = _mm512_loadu_pd(P + static_cast<std::size_t>(c[7]) * 8);
        // Round 1: pairs of rows interleaved (even fields | odd fields).
        const __m512d t0 = _mm512_unpacklo_pd(q0, q1), t1 = _mm512_unpackhi_pd(q0, q1);
        const __m512d t2 = _mm512_unpacklo_pd(q2, q3), t3 = _mm512_unpackhi_pd(q2, q3);
        const __m512d t4 = _mm512_unpacklo_pd(q4, q5), t5 = _mm512_unpackhi_pd(q4, q5);
        const __m512d t6 = _mm512_unpacklo_pd(q6, q7), t7 = _mm512_unpackhi_pd(q6, q7);
        // Round 2: 128-bit lanes of two row pairs (fields f and f+4 of rows 0-3, then of rows 4-7).
        const __m512d u0 = _mm512_shuffle_f64x2(t0, t2, 0x88), u1 = _mm512_shuffle_f64x2(t0, t2, 0xDD);
        const __m512d u2 = _mm512_shuffle_f64x2(t1, t3, 0x88), u3 = _mm512_shuffle_f64x2(t1, t3, 0xDD);
        const __m512d u4 = _mm512_shuffle_f64x2(t4, t6, 0x88), u5 = _mm512_shuffle_f64x2(t4, t6, 0xDD);
        const __m512d u6 = _mm512_shuffle_f64x2(t5, t7, 0x88), u7 = _mm512_shuffle_f64x2(t5, t7, 0xDD);
        // Round 3: one field of all eight rows per register.
        const __m512d rx = _mm512_shuffle_f64x2(u0, u4, 0x88), vx = _mm512_shuffle_f64x2(u0, u4, 0xDD);
        const __m512d rz = _mm512_shuffle_f64x2(u1, u5, 0x88), vz = _mm512_shuffle_f64x2(u1, u5, 0xDD);
        const __m512d ry = _mm512_shuffle_f64x2(u2, u6, 0x88), vy = _mm512_shuffle_f64x2(u2, u6, 0xDD);
        const __m512d qt = _mm512_shuffle_f64x2(u3, u7, 0x88), qn = _mm512_shuffle_f64x2(u3, u7, 0xDD);
        const __m512i s = _mm512_castsi256_si512(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(cs + k)));
        __m512d ix = r1x, iy = r1y, iz = r1z;
        if (!in.one_image) { // the candidates' images select their reference points from the registers
            const __m512i s64 = _mm512_cvtepi32_epi64(_mm512_castsi512_si256(s));
            ix = _mm512_permutexvar_pd(s64, tabx);
            iy = _mm512_permutexvar_pd(s64, taby);
            iz = _mm512_permutexvar_pd(s64, tabz);
        }
        GRANSHOCK_SCREEN_BODY(_mm512, rx, ry, rz, qt, vx, vy, vz, ix, iy, iz, ;)
        __mmask8 keep = _mm512_cmp_pd_mask(b, zero, _CMP_LT_OQ);
        keep = _mm512_mask_cmp_pd_mask(keep, bb, vr, _CMP_GE_OQ);
        keep = _mm512_mask_cmp_pd_mask(keep, r2m1, lim, _CMP_LT_OQ);
        keep = _mm512_mask_cmp_pd_mask(keep, r2m1j, limj, _CMP_LT_OQ);
        const __m512i j = _mm512_castsi256_si512(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(c)));
        const __mmask16 kj = _mm512_mask_cmpneq_epi32_mask(static_cast<__mmask16>(keep), j, self);
        _mm512_mask_compressstoreu_epi32(out_j + ns, kj, j);
        _mm512_mask_compressstoreu_epi32(out_s + ns, kj, s);
        ns += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(kj)));
    }
    return ns;
}

#undef GRANSHOCK_SCREEN_BODY

struct Choice {
    ScreenFn fn;
    ScreenIsa isa;
};

Choice best_supported() {
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f")) return {pair_screen_avx512, ScreenIsa::avx512};
    if (__builtin_cpu_supports("avx2")) return {pair_screen_avx2, ScreenIsa::avx2};
    return {pair_screen_sse2, ScreenIsa::sse2};
}

} // namespace

#else

namespace {
struct Choice {
    ScreenFn fn;
    ScreenIsa isa;
};
Choice best_supported() { return {pair_screen_sse2, ScreenIsa::sse2}; }
} // namespace

#endif

namespace {
Choice& current() {
    static Choice c = best_supported();
    return c;
}
} // namespace

ScreenFn pair_screen() { return current().fn; }
ScreenIsa pair_screen_isa() { return current().isa; }

const char* pair_screen_isa_name() {
    switch (current().isa) {
    case ScreenIsa::avx512: return "avx512";
    case ScreenIsa::avx2: return "avx2";
    default: return "sse2";
    }
}

bool force_pair_screen_isa(ScreenIsa isa) {
    if (isa == ScreenIsa::sse2) {
        current() = {pair_screen_sse2, ScreenIsa::sse2};
        return true;
    }
#if defined(GRANSHOCK_X86)
    __builtin_cpu_init();
    if (isa == ScreenIsa::avx2 && __builtin_cpu_supports("avx2")) {
        current() = {pair_screen_avx2, ScreenIsa::avx2};
        return true;
    }
    if (isa == ScreenIsa::avx512 && __builtin_cpu_supports("avx512f")) {
        current() = {pair_screen_avx512, ScreenIsa::avx512};
        return true;
    }
#endif
    return false;
}

} // namespace granshock::md
