# Mesh files, the only C++ in the tree: a thin C ABI over OpenMesh.
# mesh_file.cpp is the entry; a scanner per format, the polygon checks, the
# OpenMesh cross-check and the writers share the io-internal headers.
# mesh_set.c (C) reads a set of meshes of one connectivity.
elsa_sources += files('mesh_file.cpp', 'text_scan.cpp', 'obj.cpp', 'off.cpp', 'ply.cpp', 'stl.cpp',
                      'polygons.cpp', 'openmesh_check.cpp', 'writers.cpp', 'mesh_set.c')
elsa_headers += {'io' : files('mesh_file.h', 'mesh_set.h')}
