/* Recording failures: every fallible function returns through geo_fail(),
 * declared in geo/core.h since code built on libgeo reports the same way. */
#ifndef GEO_INTERNAL_ERROR_H
#define GEO_INTERNAL_ERROR_H

#include "geo/core.h"

#endif
