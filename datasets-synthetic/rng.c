/* elsa synth: xoshiro256** seeded by splitmix64, Box-Muller normals. */
#include <math.h>

#include "synth.h"

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

void elsa_synth_rng_seed(elsa_synth_rng *r, uint64_t seed)
{
    uint64_t x = seed;
    for (int i = 0; i < 4; i++)
        r->s[i] = splitmix64(&x);
}

static inline uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

uint64_t elsa_synth_rng_next(elsa_synth_rng *r)
{
    uint64_t *s = r->s;
    const uint64_t result = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double elsa_synth_rng_uniform(elsa_synth_rng *r)
{
    return (double)(elsa_synth_rng_next(r) >> 11) * 0x1.0p-53;
}

double elsa_synth_rng_normal(elsa_synth_rng *r)
{
    /* u1 in (0, 1] so the logarithm is finite. */
    double u1 = 1.0 - elsa_synth_rng_uniform(r), u2 = elsa_synth_rng_uniform(r);
    return sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
}
