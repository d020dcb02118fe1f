# tests/render: pictures, PNG, font, colour maps and plots (lib/render), and
# the `elsa render` / `elsa plot` command lines.  They carry the LSan
# suppressions for Mesa (lsan.supp: leaks inside OSMesa/LLVM only, never
# elsa's own) in their own environment.
render_env = environment()
render_env.set('ELSA_DATA', data_dir)
render_env.set('CMOCKA_MESSAGE_OUTPUT', 'stdout')
render_env.set('ASAN_OPTIONS', 'detect_leaks=1:abort_on_error=1')
render_env.set('UBSAN_OPTIONS', 'print_stacktrace=1:halt_on_error=1')
render_env.set('LSAN_OPTIONS', 'suppressions=' + meson.current_source_dir() / 'lsan.supp'
  + ':print_suppressions=0')

elsa_tests += [{'name' : 'render', 'sources' : files('test_render.c'),
                'suites' : ['render', 'unit'], 'env' : render_env, 'timeout' : 180,
                'workdir' : meson.current_build_dir()},
  {'name' : 'render_cli', 'script' : files('test_cli.sh'), 'args' : [elsa_exe.full_path()],
   'depends' : elsa_exe, 'suites' : ['render', 'unit'], 'env' : render_env, 'timeout' : 180,
   'workdir' : meson.current_build_dir()}]
