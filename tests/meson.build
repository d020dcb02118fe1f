# Tests: each module folder appends [name, sources, suites, timeout, extra
# dependencies] (the last two optional) to elsa_tests; this file builds and
# registers them all the same way.
elsa_tests = []
test_env = environment()
test_env.set('ELSA_DATA', data_dir)
test_env.set('ELSA_BUILD', meson.project_build_root())
test_env.set('ELSA_SOURCE', meson.project_source_root())
test_env.set('CMOCKA_MESSAGE_OUTPUT', 'stdout')
test_env.set('ASAN_OPTIONS', 'detect_leaks=1:abort_on_error=1')
test_env.set('UBSAN_OPTIONS', 'print_stacktrace=1:halt_on_error=1')

testutil = static_library('testutil', files('common/testutil.c'),
  dependencies : [elsa_dep, cmocka_dep])
test_args = []
if openmp_dep.found()
  test_args += '-DELSA_TEST_OPENMP=1'
endif
if blas_dep.name() == 'openblas'
  test_args += '-DELSA_TEST_OPENBLAS=1'
endif
testutil_dep = declare_dependency(link_with : testutil,
  include_directories : include_directories('common'),
  dependencies : [elsa_dep, cmocka_dep],
  compile_args : test_args)

subdir('core')
subdir('linalg')
subdir('mesh')
subdir('io')
subdir('embed')
subdir('conformal')
subdir('interp')
subdir('store')
subdir('stats')
subdir('procrustes')
subdir('synth')
subdir('apps')
subdir('hostile')
subdir('render')
subdir('analysis')

foreach t : elsa_tests
  exe = executable('test_' + t[0], t[1],
    dependencies : [testutil_dep] + (t.length() > 4 ? t[4] : []))
  test(t[0], exe, suite : t[2], env : test_env, timeout : t.length() > 3 ? t[3] : 120,
       workdir : meson.current_build_dir())
endforeach
