# tests/conformal: discrete conformal factors, the sphere, the morph,
# close-holes; the command line through the built elsa.
elsa_tests += [{'name' : 'conformal', 'sources' : files('test_conformal.c'),
                'suites' : ['conformal', 'unit'], 'timeout' : 600},
  {'name' : 'conformal_cli', 'script' : files('test_cli.sh'), 'args' : [elsa_exe.full_path()],
   'depends' : elsa_exe, 'suites' : ['conformal', 'unit'], 'timeout' : 300,
   'workdir' : meson.current_build_dir()}]
