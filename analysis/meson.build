# analysis

# bench_synth: 600 faces of 10k vertices (issue 3: under 30 s)
bench_synth_exe = executable('bench_synth', files('bench_synth.c'),
  dependencies : elsa_synth_dep)
benchmark('synth_faces_600', bench_synth_exe, timeout : 600)
