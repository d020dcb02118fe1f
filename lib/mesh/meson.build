elsa_sources += files('mesh.c', 'topology.c', 'geometry.c')
elsa_headers += {'mesh' : files('mesh.h', 'topology.h', 'geometry.h')}
