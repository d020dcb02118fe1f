elsa_tests += [['embed_closure', files('test_closure.c'), ['unit', 'embed']],
               ['embed_embedder', files('test_embed.c'), ['unit', 'embed'], 300],
               ['embed_holonomy', files('test_holonomy.c'), ['unit', 'embed'], 300],
               ['embed_target', files('test_target.c'), ['unit', 'embed'], 300]]

# The repair's tests use the benchmark's synthetic mesh: elsa_synth_dep.
test_embed_repair_exe = executable('test_embed_repair', files('test_repair.c'),
  dependencies : [testutil_dep, elsa_synth_dep])
test('embed_repair', test_embed_repair_exe, suite : ['unit', 'embed'], env : test_env,
  timeout : 300, workdir : meson.current_build_dir())

# A real pose set through the command line (skipped without the shared data).
test('embed_real_cli', find_program('sh'),
  args : [files('test_real_cli.sh'), elsa_exe.full_path()],
  depends : elsa_exe, suite : ['embed', 'integration'], env : test_env, timeout : 300,
  workdir : meson.current_build_dir())
