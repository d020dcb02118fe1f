/* elsa: Edge-Length Shape Analysis.  The umbrella header: includes every
 * public module.  Conventions shared by all of them: status codes and the
 * error context in core/context.h; row-major arrays; edge order as in
 * mesh/topology.h. */
#ifndef ELSA_H
#define ELSA_H

#include "core/context.h"
#include "core/file.h"
#include "core/rng.h"
#include "linalg/spd.h"
#include "mesh/mesh.h"
#include "mesh/topology.h"
#include "mesh/manifold.h"
#include "mesh/geometry.h"
#include "mesh/rigid.h"
#include "mesh/predicates.h"
#include "mesh/intersect.h"
#include "io/mesh_file.h"
#include "io/mesh_set.h"
#include "store/store.h"
#include "stats/stats.h"
#include "procrustes/set.h"
#include "procrustes/distance.h"
#include "procrustes/opa.h"
#include "procrustes/gpa.h"
#include "render/image.h"
#include "render/colormap.h"
#include "render/sheet.h"
#include "render/plot.h"
#include "embed/closure.h"
#include "embed/holonomy.h"
#include "embed/dihedral.h"
#include "embed/reconstruct.h"
#include "embed/polish.h"
#include "embed/repair.h"
#include "embed/embedder.h"
#include "embed/plausibility.h"
#include "embed/target.h"
#include "conformal/conformal.h"
#include "interp/combine.h"
#include "interp/path.h"
#include "interp/clamp.h"
#include "interp/sequence.h"

#endif
