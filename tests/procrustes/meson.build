# tests/procrustes: distances, OPA and GPA (unit), the cross-check against
# R shapes (suite r: skips without Rscript or the package), and the
# `elsa procrustes` command.
elsa_tests += [['procrustes', files('test_procrustes.c'), ['procrustes', 'unit']]]
elsa_tests += [['procrustes_r', files('test_procrustes_r.c'), ['procrustes', 'r'], 300]]
procrustes_cli_exe = executable('test_procrustes_cli', files('test_procrustes_cli.c'),
  dependencies : testutil_dep)
test('procrustes_cli', procrustes_cli_exe, args : [elsa_exe], suite : ['procrustes', 'integration'],
  env : test_env, timeout : 120, workdir : meson.current_build_dir())
