elsa_sources += files('closure.c', 'holonomy.c', 'dihedral.c', 'reconstruct.c', 'polish.c', 'embedder.c')
elsa_headers += {'embed' : files('closure.h', 'holonomy.h', 'dihedral.h', 'reconstruct.h', 'polish.h',
                                 'embedder.h')}
