elsa_sources += files('closure.c', 'dihedral.c', 'reconstruct.c', 'polish.c', 'embedder.c')
elsa_headers += {'embed' : files('closure.h', 'dihedral.h', 'reconstruct.h', 'polish.h',
                                 'embedder.h')}
