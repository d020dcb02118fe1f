elsa_sources += files('mesh.c', 'topology.c', 'geometry.c', 'rigid.c', 'manifold.c')
elsa_headers += {'mesh' : files('mesh.h', 'topology.h', 'geometry.h', 'rigid.h', 'manifold.h')}
