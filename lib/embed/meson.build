elsa_sources += files('closure.c', 'holonomy.c', 'dihedral.c', 'reconstruct.c', 'polish.c', 'repair.c',
                     'embedder.c', 'plausibility.c', 'target.c')
elsa_headers += {'embed' : files('closure.h', 'holonomy.h', 'dihedral.h', 'reconstruct.h', 'polish.h',
                                 'repair.h', 'embedder.h', 'plausibility.h', 'target.h')}
