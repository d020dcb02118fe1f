/* elsa core: splitmix64 and xoshiro256**, Box-Muller normals. */
#include "core/rng.h"

#include <math.h>

uint64_t elsa_splitmix64(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

double elsa_splitmix64_uniform(uint64_t *state)
{
    return (double)(elsa_splitmix64(state) >> 11) * 0x1.0p-53;
}

void elsa_rng_seed(elsa_rng *r, uint64_t seed)
{
    for (int i = 0; i < 4; i++)
        r->s[i] = elsa_splitmix64(&seed);
}

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

uint64_t elsa_rng_next(elsa_rng *r)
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

double elsa_rng_uniform(elsa_rng *r)
{
    return (double)(elsa_rng_next(r) >> 11) * 0x1.0p-53;
}

double elsa_rng_normal(elsa_rng *r)
{
    double u = elsa_rng_uniform(r), v = elsa_rng_uniform(r);
    return sqrt(-2.0 * log(1.0 - u)) * cos(2.0 * M_PI * v);
}
