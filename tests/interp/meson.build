elsa_tests += [{'name' : 'interp_combine', 'sources' : files('test_combine.c'),
                'suites' : ['unit', 'interp']}]

# Paths, clamping and sequences; they use the synthetic generators.
elsa_tests += [{'name' : 'interp_sequence', 'sources' : files('test_sequence.c'),
  'deps' : [elsa_synth_dep], 'suites' : ['interp', 'unit'], 'timeout' : 600,
  'workdir' : meson.current_build_dir()}]

# The `elsa interp` command line: outputs and every error path with its exit code.
elsa_tests += [{'name' : 'interp_cli', 'script' : files('test_interp_cli.sh'),
  'args' : [elsa_exe.full_path()], 'depends' : elsa_exe, 'suites' : ['interp', 'unit'],
  'timeout' : 600, 'workdir' : meson.current_build_dir()}]
