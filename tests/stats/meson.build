# tests/stats: statistics in edge-length space.
test_stats_exe = executable('test_stats', files('test_stats.c'),
  dependencies : [testutil_dep, elsa_synth_dep])
test('stats', test_stats_exe, suite : ['stats', 'unit'], env : test_env, timeout : 300,
  workdir : meson.current_build_dir())

test_retrieval_exe = executable('test_retrieval', files('test_retrieval.c'),
  dependencies : [testutil_dep, elsa_synth_dep])
test('retrieval', test_retrieval_exe, suite : ['stats', 'unit'], env : test_env, timeout : 120,
  workdir : meson.current_build_dir())

# The command line: outputs, results read back, every error path's exit code.
test('stats_cli', find_program('sh'),
  args : [files('test_stats_cli.sh'), elsa_exe.full_path()],
  depends : elsa_exe, suite : ['stats', 'unit'], env : test_env, timeout : 600,
  workdir : meson.current_build_dir())
