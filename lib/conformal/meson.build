elsa_sources += files('factors.c', 'sphere.c', 'morph.c', 'close_holes.c')
elsa_headers += {'conformal' : files('conformal.h')}
