# tests/store: the HDF5 shape-space store, `elsa import/export/info` on
# stores, and the kill test (slow).
elsa_tests += [['store', files('test_store.c'), ['store', 'unit'], 300]]

# These drive the elsa program itself (elsa_exe from apps/).
store_cli_exe = executable('test_store_cli', files('test_store_cli.c'),
  dependencies : testutil_dep)
test('store_cli', store_cli_exe, args : [elsa_exe], suite : ['store', 'integration'],
  env : test_env, timeout : 120, workdir : meson.current_build_dir())
store_kill_exe = executable('test_store_kill', files('test_store_kill.c'),
  dependencies : testutil_dep)
test('store_kill', store_kill_exe, args : [elsa_exe], suite : ['store', 'slow'],
  env : test_env, timeout : 300, workdir : meson.current_build_dir())
import_repair_exe = executable('test_import_repair', files('test_import_repair.c'),
  dependencies : testutil_dep)
test('import_repair', import_repair_exe, args : [elsa_exe], suite : ['store', 'integration'],
  env : test_env, timeout : 300, workdir : meson.current_build_dir())
