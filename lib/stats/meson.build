# lib/stats: statistics in edge-length space.
elsa_sources += files('selection.c', 'data.c', 'stripe_pass.c', 'mean.c', 'pca.c', 'quality.c',
  'distance.c', 'expression.c', 'validity.c', 'compare.c', 'examples.c',
  'retrieval.c')
elsa_headers += {'stats' : files('stats.h', 'selection.h', 'data.h', 'mean.h', 'pca.h',
  'quality.h', 'distance.h', 'expression.h', 'validity.h', 'compare.h', 'examples.h', 'retrieval.h')}
