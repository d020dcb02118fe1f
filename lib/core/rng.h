/* elsa core: deterministic pseudo-random numbers.
 *
 * The same seed gives the same stream on every machine with IEEE doubles
 * (and, for the normals, the same libm); nothing here is global, so streams
 * in different threads do not interfere.  Two generators:
 *
 *   - splitmix64 (Steele, Lea & Flood 2014): a 64-bit counter stepped by
 *     the golden ratio and hashed; one word of state, for short uniform
 *     streams (test data, benchmark perturbations) and to seed the other.
 *   - xoshiro256** (Blackman & Vigna 2018), seeded by four splitmix64
 *     outputs: the library's generator (specificity samples, permutations)
 *     and that of the synthetic sets (datasets-synthetic).
 *
 * Uniforms have 53 random bits: (bits >> 11) * 2^-53, in [0, 1).
 */
#ifndef ELSA_CORE_RNG_H
#define ELSA_CORE_RNG_H

#include <stdint.h>

#include "core/context.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Steps *state and returns its next 64 random bits (splitmix64). */
ELSA_API uint64_t elsa_splitmix64(uint64_t *state);

/* The next splitmix64 output of *state as a uniform in [0, 1). */
ELSA_API double elsa_splitmix64_uniform(uint64_t *state);

/* xoshiro256** state; seed it with elsa_rng_seed before use. */
typedef struct elsa_rng {
    uint64_t s[4];
} elsa_rng;

/* Seeds r from a 64-bit seed (any value, 0 included). */
ELSA_API void elsa_rng_seed(elsa_rng *r, uint64_t seed);
/* The next 64 random bits. */
ELSA_API uint64_t elsa_rng_next(elsa_rng *r);
/* Uniform in [0, 1). */
ELSA_API double elsa_rng_uniform(elsa_rng *r);
/* Standard normal N(0, 1) by Box-Muller: two uniforms u, v per call give
 * sqrt(-2 log(1 - u)) cos(2 pi v); the second value of the pair is not
 * kept, so the stream has no hidden state. */
ELSA_API double elsa_rng_normal(elsa_rng *r);

#ifdef __cplusplus
}
#endif
#endif
