/* elsa store: HDF5's Fletcher-32 chunk checksum, summed piece by piece. */
#include "store/store_internal.h"

#include <string.h>
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define STORE_FLETCHER_AVX2 1
#endif
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

/* HDF5 (H5_checksum_fletcher32) reads the bytes as big-endian 16-bit words
 * w_0..w_{n-1} and returns sum2 << 16 | sum1 with, modulo 65535,
 *     sum1 = sum_i w_i,   sum2 = sum_i (n - i) w_i,
 * each reduced by end-around carries, so a non-zero sum that is 0 modulo
 * 65535 reads 0xffff and only all-zero data give 0.  A piece of m words at
 * word offset o therefore adds A = sum_j w_j to sum1 and (n - o) A - B,
 * B = sum_j j w_j, to sum2: the pieces can come in any grouping. */

/* Folds per-lane sums of `steps` steps of L words (lane l: words j0 + L t
 * + l) into a, b (mod 65535) and raw (any non-zero). */
static void lanes_fold(const uint32_t *la, const uint32_t *lb, int L, uint64_t steps, uint64_t j0,
                       uint64_t *a, uint64_t *b, uint64_t *raw)
{
    uint64_t sa = 0, sb = 0;
    for (int l = 0; l < L; l++) {
        sa += la[l];
        sb += (uint64_t)L * (steps * la[l] - lb[l]) + (uint64_t)l * la[l];
    }
    *raw |= sa;
    *b = (*b + (j0 % 65535) * (sa % 65535) + sb) % 65535;
    *a = (*a + sa) % 65535;
}

#ifdef STORE_FLETCHER_AVX2
/* The words j0.. of p in steps of 32 in 32-bit lanes (as words_sums, twice
 * as wide); returns the words done. */
__attribute__((target("avx2"))) static uint64_t words_sums_avx2(const uint8_t *p, uint64_t m,
                                                                uint64_t *a, uint64_t *b,
                                                                uint64_t *raw)
{
    const __m128i swap = _mm_setr_epi8(1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14);
    uint64_t j0 = 0;
    while (j0 + 32 <= m) {
        uint64_t steps = (m - j0) / 32 > 256 ? 256 : (m - j0) / 32;
        __m256i a0 = _mm256_setzero_si256(), a1 = a0, a2 = a0, a3 = a0;
        __m256i b0 = a0, b1 = a0, b2 = a0, b3 = a0;
        const uint8_t *q = p + 2 * j0;
        for (uint64_t s = 0; s < steps; s++, q += 64) {
            __m128i u0 = _mm_shuffle_epi8(_mm_loadu_si128((const __m128i *)(const void *)q), swap);
            __m128i u1 = _mm_shuffle_epi8(
                _mm_loadu_si128((const __m128i *)(const void *)(q + 16)), swap);
            __m128i u2 = _mm_shuffle_epi8(
                _mm_loadu_si128((const __m128i *)(const void *)(q + 32)), swap);
            __m128i u3 = _mm_shuffle_epi8(
                _mm_loadu_si128((const __m128i *)(const void *)(q + 48)), swap);
            a0 = _mm256_add_epi32(a0, _mm256_cvtepu16_epi32(u0));
            a1 = _mm256_add_epi32(a1, _mm256_cvtepu16_epi32(u1));
            a2 = _mm256_add_epi32(a2, _mm256_cvtepu16_epi32(u2));
            a3 = _mm256_add_epi32(a3, _mm256_cvtepu16_epi32(u3));
            b0 = _mm256_add_epi32(b0, a0);
            b1 = _mm256_add_epi32(b1, a1);
            b2 = _mm256_add_epi32(b2, a2);
            b3 = _mm256_add_epi32(b3, a3);
        }
        uint32_t la[32], lb[32];
        _mm256_storeu_si256((__m256i *)(void *)la, a0);
        _mm256_storeu_si256((__m256i *)(void *)(la + 8), a1);
        _mm256_storeu_si256((__m256i *)(void *)(la + 16), a2);
        _mm256_storeu_si256((__m256i *)(void *)(la + 24), a3);
        _mm256_storeu_si256((__m256i *)(void *)lb, b0);
        _mm256_storeu_si256((__m256i *)(void *)(lb + 8), b1);
        _mm256_storeu_si256((__m256i *)(void *)(lb + 16), b2);
        _mm256_storeu_si256((__m256i *)(void *)(lb + 24), b3);
        lanes_fold(la, lb, 32, steps, j0, a, b, raw);
        j0 += 32 * steps;
    }
    return j0;
}
#endif

/* A and B (both mod 65535) of m words; *nonzero |= any word is non-zero. */
static void words_sums(const uint8_t *p, uint64_t m, uint64_t *A, uint64_t *B, int *nonzero)
{
    uint64_t a = 0, b = 0, j0 = 0, raw = 0;
#ifdef STORE_FLETCHER_AVX2
    if (__builtin_cpu_supports("avx2"))
        j0 = words_sums_avx2(p, m, &a, &b, &raw);
#endif
#if defined(__SSE2__)
    /* 16 words a step in 32-bit lanes: per lane la += w, lb += la, so after
     * s steps lb = sum_t (s - t) w_t, and sum_t t w_t = s la - lb; 256 steps
     * keep lb below 2^32 */
    const __m128i z = _mm_setzero_si128();
    while (j0 + 16 <= m) {
        uint64_t steps = (m - j0) / 16 > 256 ? 256 : (m - j0) / 16;
        __m128i a0 = z, a1 = z, a2 = z, a3 = z, b0 = z, b1 = z, b2 = z, b3 = z;
        const uint8_t *q = p + 2 * j0;
        for (uint64_t s = 0; s < steps; s++) {
            __m128i u = _mm_loadu_si128((const __m128i *)(const void *)(q + 32 * s));
            __m128i v = _mm_loadu_si128((const __m128i *)(const void *)(q + 32 * s + 16));
            u = _mm_or_si128(_mm_srli_epi16(u, 8), _mm_slli_epi16(u, 8));
            v = _mm_or_si128(_mm_srli_epi16(v, 8), _mm_slli_epi16(v, 8));
            a0 = _mm_add_epi32(a0, _mm_unpacklo_epi16(u, z));
            a1 = _mm_add_epi32(a1, _mm_unpackhi_epi16(u, z));
            a2 = _mm_add_epi32(a2, _mm_unpacklo_epi16(v, z));
            a3 = _mm_add_epi32(a3, _mm_unpackhi_epi16(v, z));
            b0 = _mm_add_epi32(b0, a0);
            b1 = _mm_add_epi32(b1, a1);
            b2 = _mm_add_epi32(b2, a2);
            b3 = _mm_add_epi32(b3, a3);
        }
        uint32_t la[16], lb[16];
        _mm_storeu_si128((__m128i *)(void *)la, a0);
        _mm_storeu_si128((__m128i *)(void *)(la + 4), a1);
        _mm_storeu_si128((__m128i *)(void *)(la + 8), a2);
        _mm_storeu_si128((__m128i *)(void *)(la + 12), a3);
        _mm_storeu_si128((__m128i *)(void *)lb, b0);
        _mm_storeu_si128((__m128i *)(void *)(lb + 4), b1);
        _mm_storeu_si128((__m128i *)(void *)(lb + 8), b2);
        _mm_storeu_si128((__m128i *)(void *)(lb + 12), b3);
        lanes_fold(la, lb, 16, steps, j0, &a, &b, &raw);
        j0 += 16 * steps;
    }
#endif
    for (; j0 < m; j0++) {
        uint64_t w = (uint64_t)p[2 * j0] << 8 | p[2 * j0 + 1];
        raw |= w;
        a = (a + w) % 65535;
        b = (b + (j0 % 65535) * w) % 65535;
    }
    *A = a;
    *B = b;
    *nonzero |= raw != 0;
}

void store_fletcher_add(store_fletcher *f, const void *bytes, uint64_t nbytes, uint64_t offset,
                        uint64_t total)
{
    uint64_t A = 0, B = 0;
    int nz = 0;
    words_sums(bytes, nbytes / 2, &A, &B, &nz);
    f->nonzero |= nz;
    f->sum1 = (uint32_t)((f->sum1 + A) % 65535);
    f->sum2 = (uint32_t)((f->sum2 + ((total - offset) / 2 % 65535) * A + 65535 - B) % 65535);
}

uint32_t store_fletcher_value(const store_fletcher *f)
{
    if (!f->nonzero)
        return 0;
    uint32_t s1 = f->sum1 ? f->sum1 : 0xffff, s2 = f->sum2 ? f->sum2 : 0xffff;
    return s2 << 16 | s1;
}
