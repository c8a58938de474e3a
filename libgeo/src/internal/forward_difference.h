/* Forward differencing kernels shared by curves and patches (book §8.14). */
#ifndef GEO_INTERNAL_FORWARD_DIFFERENCE_H
#define GEO_INTERNAL_FORWARD_DIFFERENCE_H

#include <stdint.h>

/* Steps between restarts from a directly computed start, and how many
 * independent cubics run side by side. */
#define GEO_FD_BLOCK 64u
#define GEO_FD_LANES 4u

/* Evaluates `lanes` (<= GEO_FD_LANES) cubics given by power-basis
 * coefficients a[l] (4 x xyz) at u0[l] + i*h, i < count[l] (<= GEO_FD_BLOCK),
 * into out[l][i * 3 ...]. */
void geo_fd_cubic_lanes(const double *const a[], const double u0[], uint32_t lanes, double h,
                        const uint32_t count[], float *const out[]);

#endif
