elsa_tests += [['core_context', files('test_context.c'), ['unit']],
  ['core_file', files('test_file.c'), ['unit']]]
test('core_exports', find_program('sh'),
  args : [files('test_exports.sh'), elsa_lib.get_shared_lib().full_path()],
  depends : elsa_lib.get_shared_lib(), suite : ['unit'])
