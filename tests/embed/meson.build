elsa_tests += [{'name' : 'embed_closure', 'sources' : files('test_closure.c'),
                'suites' : ['unit', 'embed']},
  {'name' : 'embed_embedder', 'sources' : files('test_embed.c'), 'suites' : ['unit', 'embed'],
   'timeout' : 300},
  {'name' : 'embed_holonomy', 'sources' : files('test_holonomy.c'), 'suites' : ['unit', 'embed'],
   'timeout' : 300},
  {'name' : 'embed_target', 'sources' : files('test_target.c'), 'suites' : ['unit', 'embed'],
   'timeout' : 300}]

# The repair's tests use the benchmark's synthetic mesh: elsa_synth_dep.
elsa_tests += [{'name' : 'embed_repair', 'sources' : files('test_repair.c'),
  'deps' : [elsa_synth_dep], 'suites' : ['unit', 'embed'], 'timeout' : 300,
  'workdir' : meson.current_build_dir()}]

# A real pose set through the command line (skipped without the shared data).
elsa_tests += [{'name' : 'embed_real_cli', 'script' : files('test_real_cli.sh'),
  'args' : [elsa_exe.full_path()], 'depends' : elsa_exe, 'suites' : ['embed', 'integration'],
  'timeout' : 300, 'workdir' : meson.current_build_dir()}]
