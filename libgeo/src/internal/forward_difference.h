/* Forward differencing kernel shared by curves and patches (book §8.14). */
#ifndef GEO_INTERNAL_FORWARD_DIFFERENCE_H
#define GEO_INTERNAL_FORWARD_DIFFERENCE_H

#include <stdint.h>

/* Points between restarts from the exact polynomial (a multiple of 4). */
#define GEO_FD_BLOCK 256u

/* `count` points of the cubic with power-basis coefficients a (4 x xyz) at
 * u0 + i*h into out (xyz float). */
void geo_fd_cubic(const double *a, double u0, double h, uint32_t count, float *out);

#endif
