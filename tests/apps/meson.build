# The command line: dispatcher, info, embed (shell driver of the built binary).
test('apps_cli', find_program('sh'),
  args : [files('test_cli.sh'), elsa_exe.full_path()],
  depends : elsa_exe, suite : ['apps', 'unit'], env : test_env, timeout : 300,
  workdir : meson.current_build_dir())
