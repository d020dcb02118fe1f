elsa_tests += [['core_context', files('test_context.c'), ['unit']],
  ['core_file', files('test_file.c'), ['unit']],
  ['core_rng', files('test_rng.c'), ['unit']]]
test('core_exports', find_program('sh'),
  args : [files('test_exports.sh'), elsa_lib.get_shared_lib().full_path()],
  depends : elsa_lib.get_shared_lib(), suite : ['unit'])
# README's library example, compiled and run as README shows it: against the
# build tree and an installed (meson install --destdir) tree, dynamic and
# static.  After the whole build (it installs it).
test('readme_example', find_program('sh'),
  args : [files('test_readme_example.sh'), meson.project_source_root() / 'README.md',
          meson.project_build_root(), get_option('b_sanitize')],
  depends : [elsa_lib.get_shared_lib(), elsa_lib.get_static_lib(), elsa_exe],
  suite : ['integration'], env : test_env, timeout : 300, is_parallel : false)
