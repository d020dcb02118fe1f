/* elsa: Edge-Length Shape Analysis.  The umbrella header: includes every
 * public module.  Conventions shared by all of them: status codes and the
 * error context in core/context.h; row-major arrays; edge order as in
 * mesh/topology.h. */
#ifndef ELSA_H
#define ELSA_H

#include "core/context.h"
#include "mesh/mesh.h"
#include "mesh/topology.h"
#include "mesh/geometry.h"
#include "io/mesh_file.h"

#endif
