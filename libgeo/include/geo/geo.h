/* libgeo — geometry processing and procedural content toolkit.
 * Umbrella header: includes every public module that is available in this
 * build. Each module header is also usable on its own. */
#ifndef GEO_GEO_H
#define GEO_GEO_H

#include "geo/core.h"
#include "geo/vecmath.h"
#include "geo/mesh.h"
#include "geo/io.h"
#include "geo/scene.h"
#include "geo/uv.h"
#include "geo/draco.h"
#include "geo/shapes.h"
#include "geo/raster.h"
#include "geo/image.h"
#include "geo/noise.h"
#include "geo/terrain.h"
#include "geo/fractal.h"
#include "geo/curve.h"
#include "geo/patch.h"
#include "geo/pn.h"
#include "geo/subdivide.h"
#include "geo/opensubdiv.h"
#include "geo/lod.h"
#include "geo/lod_peer.h"
#include "geo/compare.h"
#include "geo/polygon.h"
#include "geo/bsp.h"
#include "geo/mesh_order.h"
#include "geo/cgal.h"
#include "geo/cgal_uv.h"

#endif /* GEO_GEO_H */
