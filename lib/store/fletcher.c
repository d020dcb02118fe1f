/* elsa store: HDF5's Fletcher-32 chunk checksum, summed piece by piece. */
#include "store/store_internal.h"

#include <string.h>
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

/* A and B (both mod 65535) of m words; *nonzero |= any word is non-zero. */
static void words_sums(const uint8_t *p, uint64_t m, uint64_t *A, uint64_t *B, int *nonzero)
{
    uint64_t a = 0, b = 0, j0 = 0, raw = 0;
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
        uint64_t sa = 0, sb = 0; /* lane l holds the words j0 + 16 t + l */
        for (int l = 0; l < 16; l++) {
            sa += la[l];
            sb += 16 * (steps * la[l] - lb[l]) + (uint64_t)l * la[l];
        }
        raw |= sa;
        b = (b + (j0 % 65535) * (sa % 65535) + sb) % 65535;
        a = (a + sa) % 65535;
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
