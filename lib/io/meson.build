# The only C++ in the tree: a thin C ABI over OpenMesh.  mesh_file.cpp is the
# entry; a scanner per format, the polygon checks, the OpenMesh cross-check
# and the writers share the io-internal headers.
elsa_sources += files('mesh_file.cpp', 'text_scan.cpp', 'obj.cpp', 'off.cpp', 'ply.cpp', 'stl.cpp',
                      'polygons.cpp', 'openmesh_check.cpp', 'writers.cpp')
elsa_headers += {'io' : files('mesh_file.h')}
