# tests/conformal: discrete conformal factors, the sphere, the morph,
# close-holes; the command line through the built elsa.
elsa_tests += [['conformal', files('test_conformal.c'), ['conformal', 'unit'], 600]]
test('conformal_cli', find_program('sh'),
  args : [files('test_cli.sh'), elsa_exe.full_path()],
  depends : elsa_exe, suite : ['conformal', 'unit'], env : test_env, timeout : 300,
  workdir : meson.current_build_dir())
