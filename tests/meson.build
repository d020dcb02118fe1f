# Tests: each folder (notebooks-c too) appends its tests to elsa_tests; the
# loop at the end registers them all the same way.  An entry is a dict:
#   'name', 'suites'  the test's name and suites;
#   one of 'sources'  a cmocka program built against tests/common (with
#                     'deps', its extra dependencies),
#          'script'   a shell script run by sh (its arguments in 'args'),
#          'program'  an executable or program built elsewhere;
#   optional 'args', 'depends', 'env' (default test_env), 'timeout'
#   (default 120 s), 'workdir' (default this folder of the build),
#   'is_parallel' (default true).
test_env = environment()
test_env.set('ELSA_DATA', data_dir)
test_env.set('ELSA_BUILD', meson.project_build_root())
test_env.set('ELSA_SOURCE', meson.project_source_root())
test_env.set('CMOCKA_MESSAGE_OUTPUT', 'stdout')
test_env.set('ASAN_OPTIONS', 'detect_leaks=1:abort_on_error=1')
test_env.set('UBSAN_OPTIONS', 'print_stacktrace=1:halt_on_error=1')

if cmocka_dep.found()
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
endif
if fuzz_opt.enabled()
  subdir('fuzz')
endif

sh = find_program('sh')
foreach t : elsa_tests
  args = t.get('args', [])
  if t.has_key('sources')
    prog = executable('test_' + t['name'], t['sources'],
      dependencies : [testutil_dep] + t.get('deps', []))
  elif t.has_key('script')
    prog = sh
    args = [t['script']] + args
  else
    prog = t['program']
  endif
  test(t['name'], prog, args : args, depends : t.get('depends', []), suite : t['suites'],
    env : t.get('env', test_env), timeout : t.get('timeout', 120),
    workdir : t.get('workdir', meson.current_build_dir()),
    is_parallel : t.get('is_parallel', true))
endforeach
