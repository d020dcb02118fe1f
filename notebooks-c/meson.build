# notebooks-c: the numbered tutorials.  Each folder holds one main.c, built
# as build/notebooks-c/<folder>/tutorial_NN, and is run by
# `meson test --suite tutorial` on small synthetic data into a scratch folder
# of the build tree (<folder>/test-out), so the tutorials never rot.
tutorial_inc = include_directories('common')
tutorial_deps = [elsa_dep, elsa_synth_dep]

tutorial_env = environment()
tutorial_env.set('ASAN_OPTIONS', 'detect_leaks=1:abort_on_error=1')
tutorial_env.set('UBSAN_OPTIONS', 'print_stacktrace=1:halt_on_error=1')
tutorial_env.set('OPENBLAS_NUM_THREADS', '1')
# Mesa's OSMesa/LLVM keep allocations until exit: the render tests' suppressions
# (leaks inside Mesa only, never elsa's own).
tutorial_env.set('LSAN_OPTIONS', 'suppressions=' + meson.project_source_root() / 'tests'
  / 'render' / 'lsan.supp' + ':print_suppressions=0')

tutorials = ['01_import', '02_mean_shape', '03_pca_modes', '04_interpolate',
             '05_expressions', '06_procrustes_vs_edges', '07_embed_api']

foreach name : tutorials
  subdir(name)   # defines tutorial_exe
  elsa_tests += [{'name' : name, 'program' : tutorial_exe,
    'args' : [meson.current_build_dir() / name / 'test-out'], 'suites' : ['tutorial', 'unit'],
    'env' : tutorial_env, 'workdir' : meson.project_build_root()}]
endforeach
