/* libgeo — geometry processing and procedural content toolkit.
 * Umbrella header: includes every public module that is available in this
 * build. Each module header is also usable on its own. */
#ifndef GEO_GEO_H
#define GEO_GEO_H

#include "geo/core.h"
#include "geo/vecmath.h"
#include "geo/mesh.h"
#include "geo/io.h"
#include "geo/draco.h"
#include "geo/uv.h"

#endif /* GEO_GEO_H */
