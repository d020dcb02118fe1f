# datasets-synthetic: generators of mesh sets with known truth,
# a static library used by `elsa synth`, the tests and the benchmarks.
# The packed ICT face model (data/ict-face): where elsa synth ict finds it.
ict_model_source = meson.project_source_root() / 'data' / 'ict-face' / 'ict-face.h5'
ict_model_installed = get_option('prefix') / get_option('datadir') / 'elsa' / 'ict-face.h5'
install_data('../data/ict-face/ict-face.h5', '../data/ict-face/LICENSE',
  rename : ['ict-face.h5', 'ict-face.LICENSE'],
  install_dir : get_option('datadir') / 'elsa')

elsa_synth_lib = static_library('elsa_synth',
  files('set.c', 'icosahedron.c', 'bend.c', 'barbell.c', 'arm.c',
        'torus_barrel.c', 'faces.c', 'ict.c', 'ict_model.c'),
  c_args : ['-DELSA_ICT_MODEL_SOURCE="' + ict_model_source + '"',
            '-DELSA_ICT_MODEL_INSTALLED="' + ict_model_installed + '"'],
  dependencies : [elsa_dep, hdf5_dep])
elsa_synth_dep = declare_dependency(link_with : elsa_synth_lib,
  include_directories : include_directories('.'),
  dependencies : elsa_dep)
