# tests/stats: statistics in edge-length space.
elsa_tests += [{'name' : 'stats', 'sources' : files('test_stats.c'), 'deps' : [elsa_synth_dep],
                'suites' : ['stats', 'unit'], 'timeout' : 300,
                'workdir' : meson.current_build_dir()},
  {'name' : 'retrieval', 'sources' : files('test_retrieval.c'), 'deps' : [elsa_synth_dep],
   'suites' : ['stats', 'unit'], 'workdir' : meson.current_build_dir()}]

# The command line: outputs, results read back, every error path's exit code.
elsa_tests += [{'name' : 'stats_cli', 'script' : files('test_stats_cli.sh'),
  'args' : [elsa_exe.full_path()], 'depends' : elsa_exe, 'suites' : ['stats', 'unit'],
  'timeout' : 600, 'workdir' : meson.current_build_dir()}]
