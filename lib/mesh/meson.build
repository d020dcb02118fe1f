elsa_sources += files('mesh.c', 'topology.c', 'geometry.c', 'rigid.c', 'manifold.c', 'predicates.c',
                      'triangle_pair.c', 'intersect.c')
elsa_headers += {'mesh' : files('mesh.h', 'topology.h', 'geometry.h', 'rigid.h', 'manifold.h',
                                'predicates.h', 'intersect.h')}
