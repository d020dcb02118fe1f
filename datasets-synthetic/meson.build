# datasets-synthetic: generators of mesh sets with known truth,
# a static library used by `elsa synth`, the tests and the benchmarks.
elsa_synth_lib = static_library('elsa_synth',
  files('set.c', 'icosahedron.c', 'bend.c', 'barbell.c', 'arm.c',
        'torus_barrel.c', 'faces.c', 'ict.c'),
  dependencies : elsa_dep)
elsa_synth_dep = declare_dependency(link_with : elsa_synth_lib,
  include_directories : include_directories('.'),
  dependencies : elsa_dep)
