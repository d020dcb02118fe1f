# tests/synth: the synthetic generators.  They need elsa_synth_dep,
# so they are built here rather than through the shared elsa_tests loop.
test_synth_exe = executable('test_synth', files('test_synth.c'),
  dependencies : [testutil_dep, elsa_synth_dep, hdf5_dep])
test('synth', test_synth_exe, suite : ['synth', 'unit'], env : test_env, timeout : 300,
  workdir : meson.current_build_dir())

# The command line, driving the built `elsa` binary.
test('synth_cli', find_program('sh'),
  args : [files('test_cli.sh'), elsa_exe.full_path()],
  depends : elsa_exe, suite : ['synth', 'unit'], env : test_env, timeout : 300,
  workdir : meson.current_build_dir())
