# The command line: dispatcher, info, embed (shell driver of the built binary).
elsa_tests += [{'name' : 'apps_cli', 'script' : files('test_cli.sh'),
  'args' : [elsa_exe.full_path()], 'depends' : elsa_exe, 'suites' : ['apps', 'unit'],
  'timeout' : 300, 'workdir' : meson.current_build_dir()}]
