# analysis

# bench_synth: 600 faces of 10k vertices (issue 3: under 30 s)
bench_synth_exe = executable('bench_synth', files('bench_synth.c'),
  dependencies : elsa_synth_dep)
benchmark('synth_faces_600', bench_synth_exe, timeout : 600)

# bench_import: 600 meshes of 11k vertices into a store (issue 5: the store
# costs under 25% on top of parsing)
bench_import_exe = executable('bench_import', files('bench_import.c'),
  dependencies : elsa_dep)
benchmark('store_import_600', bench_import_exe, timeout : 1800,
  env : {'ELSA_DATA' : data_dir})
