# tests/synth: the synthetic generators, and the command line driving the
# built `elsa` binary.
elsa_tests += [{'name' : 'synth', 'sources' : files('test_synth.c'),
                'deps' : [elsa_synth_dep, hdf5_dep], 'suites' : ['synth', 'unit'],
                'timeout' : 300, 'workdir' : meson.current_build_dir()},
  {'name' : 'synth_cli', 'script' : files('test_cli.sh'), 'args' : [elsa_exe.full_path()],
   'depends' : elsa_exe, 'suites' : ['synth', 'unit'], 'timeout' : 300,
   'workdir' : meson.current_build_dir()}]
