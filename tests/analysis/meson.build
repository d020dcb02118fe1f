# tests/analysis: the quickest of the paper's experiment programs (analysis/)
# run into a temporary folder; their PNGs must exist, have the expected
# dimensions and not be blank.
analysis_test_env = environment()
analysis_test_env.set('ELSA_DATA', data_dir)
analysis_test_env.set('ASAN_OPTIONS', 'detect_leaks=1:abort_on_error=1')
analysis_test_env.set('UBSAN_OPTIONS', 'print_stacktrace=1:halt_on_error=1')
analysis_test_env.set('LSAN_OPTIONS', 'suppressions='
  + meson.project_source_root() / 'tests' / 'render' / 'lsan.supp' + ':print_suppressions=0')
test_figures_exe = executable('test_figures', files('test_figures.c'),
  dependencies : elsa_dep)
analysis_tested = [analysis_figures['fig01_icosahedra'], analysis_figures['fig03_arm'],
                   analysis_figures['fig09_pca_scatter']]
elsa_tests += [{'name' : 'analysis_figures', 'program' : test_figures_exe,
  'args' : [analysis_tested[0].full_path(), analysis_tested[1].full_path(),
            analysis_tested[2].full_path()],
  'depends' : analysis_tested, 'suites' : ['analysis', 'slow'], 'env' : analysis_test_env,
  'timeout' : 600, 'workdir' : meson.current_build_dir()}]
