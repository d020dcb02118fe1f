/* elsa stats: statistics in edge-length space: selections of
 * rows, means, PCA with model-quality measures, distances, expression
 * differences, validity of derived length vectors, and comparison of
 * distance matrices.  Prefix elsa_stats_*.  See README.md in this folder. */
#ifndef ELSA_STATS_STATS_H
#define ELSA_STATS_STATS_H

#include "stats/selection.h"
#include "stats/data.h"
#include "stats/mean.h"
#include "stats/pca.h"
#include "stats/quality.h"
#include "stats/distance.h"
#include "stats/expression.h"
#include "stats/validity.h"
#include "stats/compare.h"
#include "stats/examples.h"
#include "stats/retrieval.h"

#endif
