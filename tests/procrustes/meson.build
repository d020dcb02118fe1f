# tests/procrustes: distances, OPA and GPA (unit), the cross-check against
# R shapes (suite r: skips without Rscript or the package), and the
# `elsa procrustes` command.
elsa_tests += [{'name' : 'procrustes', 'sources' : files('test_procrustes.c'),
                'suites' : ['procrustes', 'unit']},
  {'name' : 'procrustes_r', 'sources' : files('test_procrustes_r.c'),
   'suites' : ['procrustes', 'r'], 'timeout' : 300},
  {'name' : 'procrustes_cli', 'sources' : files('test_procrustes_cli.c'), 'args' : [elsa_exe],
   'suites' : ['procrustes', 'integration'], 'workdir' : meson.current_build_dir()}]
