/* noise.h -- the counter-based Gaussian generator of the sensor FMUs (AttitudeSensor, PoseSensor).
 *
 *   k = floor(t / h + 1/2)                       (the sample index of time t)
 *   z0 = mix(mix(seed + G) ^ k),
 *   u_j = ((mix(z0 + (j + 1) G) >> 11) + 1) 2^-53  in (0, 1],  j = 0 .. 2 ceil(n/2) - 1
 *   (mix: the splitmix64 finalizer, G = 0x9E3779B97F4A7C15), Box-Muller on the pairs
 *   (u_2i, u_2i+1): r = sqrt(-2 ln u_2i), n_2i = r cos(2 pi u_2i+1), n_2i+1 = r sin(2 pi u_2i+1)
 *   (Box & Muller 1958; splitmix64: Steele, Lea & Flood 2014).
 *
 * A sample depends only on (seed, k), not on the call history: runs are reproducible, reset-safe
 * and identical in CS and ME.  geosmc.systems.noise.counter_normals is the same generator in Python.
 */
#ifndef GEOSMC_NOISE_H
#define GEOSMC_NOISE_H

#include <math.h>
#include <stdint.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define NOISE_GOLDEN 0x9E3779B97F4A7C15ULL
#define NOISE_MAX 6   /* most normals one call returns */

static inline uint64_t noise_mix64(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

/* n[0 .. count-1] (count <= NOISE_MAX): standard normals of (seed, k = floor(t/h + 1/2)). */
static inline void noise_normals(int seed, double t, double h, int count, double *n) {
    double k = floor(t / h + 0.5), u[NOISE_MAX];
    uint64_t kk, z0;
    int j, m = 2 * ((count + 1) / 2);
    if (!(fabs(k) < 9.0e18)) k = 0.0;   /* guarded: non-finite or huge t/h */
    if (m > NOISE_MAX) m = NOISE_MAX;
    kk = (uint64_t)(int64_t)k;
    z0 = noise_mix64(noise_mix64((uint64_t)(uint32_t)seed + NOISE_GOLDEN) ^ kk);
    for (j = 0; j < m; j++) u[j] = ((double)(noise_mix64(z0 + (uint64_t)(j + 1) * NOISE_GOLDEN) >> 11) + 1.0) * 0x1.0p-53;
    for (j = 0; 2 * j < m; j++) {
        double r = sqrt(-2.0 * log(u[2 * j])), a = 2.0 * M_PI * u[2 * j + 1];
        if (2 * j < count) n[2 * j] = r * cos(a);
        if (2 * j + 1 < count) n[2 * j + 1] = r * sin(a);
    }
}

#endif
