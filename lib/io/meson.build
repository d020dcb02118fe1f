# The only C++ in the tree: a thin C ABI over OpenMesh.
elsa_sources += files('mesh_file.cpp', 'mesh_set.c')
elsa_headers += {'io' : files('mesh_file.h', 'mesh_set.h')}
