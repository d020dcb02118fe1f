elsa_tests += [['interp_combine', files('test_combine.c'), ['unit', 'interp']]]

# Paths, clamping and sequences; they use the synthetic generators.
test_interp_sequence_exe = executable('test_interp_sequence', files('test_sequence.c'),
  dependencies : [testutil_dep, elsa_synth_dep])
test('interp_sequence', test_interp_sequence_exe, suite : ['interp', 'unit'], env : test_env,
  timeout : 600, workdir : meson.current_build_dir())

# The `elsa interp` command line: outputs and every error path with its exit code.
test('interp_cli', find_program('sh'),
  args : [files('test_interp_cli.sh'), elsa_exe.full_path()],
  depends : elsa_exe, suite : ['interp', 'unit'], env : test_env, timeout : 600,
  workdir : meson.current_build_dir())
