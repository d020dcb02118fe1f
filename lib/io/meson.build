# The only C++ in the tree: a thin C ABI over OpenMesh.
elsa_sources += files('mesh_file.cpp')
elsa_headers += {'io' : files('mesh_file.h')}
