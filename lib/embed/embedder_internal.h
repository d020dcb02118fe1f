/* elsa embed: the embedder's state, shared by embedder.c and target.c. */
#ifndef ELSA_EMBED_EMBEDDER_INTERNAL_H
#define ELSA_EMBED_EMBEDDER_INTERNAL_H

#include "embed/embedder.h"
#include "mesh/intersect.h"

struct elsa_embed_plan {
    const elsa_topology *t;
    elsa_embed_options opts;
    elsa_embed_dihedral_solver *dihedral;
    elsa_embed_reconstructor *recon;
    elsa_embed_polisher *polisher;
    double seconds_analysis;
    double *theta, *beta, *guess, *X; /* F x 3, E, E, V x 3 work */
    double *trial;                    /* E: a repair's guess (allocated at the first) */
    /* for embedding targets (embed/target.c), allocated at the first */
    double *X2, *X3, *X4, *beta2;     /* V x 3 each, E */
    elsa_intersector *intersector;
};

#endif
