elsa_tests += [{'name' : 'core_context', 'sources' : files('test_context.c'), 'suites' : ['unit']},
  {'name' : 'core_file', 'sources' : files('test_file.c'), 'suites' : ['unit']},
  {'name' : 'core_rng', 'sources' : files('test_rng.c'), 'suites' : ['unit']},
  {'name' : 'core_exports', 'script' : files('test_exports.sh'),
   'args' : [elsa_lib.get_shared_lib().full_path()], 'depends' : elsa_lib.get_shared_lib(),
   'suites' : ['unit'], 'env' : environment(), 'timeout' : 30,
   'workdir' : meson.project_build_root()}]
# README's library example, compiled and run as README shows it: against the
# build tree and an installed (meson install --destdir) tree, dynamic and
# static.  After the whole build (it installs it).
elsa_tests += [{'name' : 'readme_example', 'script' : files('test_readme_example.sh'),
  'args' : [meson.project_source_root() / 'README.md', meson.project_build_root(),
            get_option('b_sanitize')],
  'depends' : [elsa_lib.get_shared_lib(), elsa_lib.get_static_lib(), elsa_exe],
  'suites' : ['integration'], 'timeout' : 300, 'is_parallel' : false,
  'workdir' : meson.project_build_root()}]
