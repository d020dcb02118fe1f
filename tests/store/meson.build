# tests/store: the HDF5 shape-space store, `elsa import/export/info` on
# stores, and the kill test (slow).  All but the first drive the elsa
# program itself (elsa_exe from apps/).
elsa_tests += [{'name' : 'store', 'sources' : files('test_store.c'),
                'suites' : ['store', 'unit'], 'timeout' : 300},
  {'name' : 'store_cli', 'sources' : files('test_store_cli.c'), 'args' : [elsa_exe],
   'suites' : ['store', 'integration'], 'workdir' : meson.current_build_dir()},
  {'name' : 'store_kill', 'sources' : files('test_store_kill.c'), 'args' : [elsa_exe],
   'suites' : ['store', 'slow'], 'timeout' : 300, 'workdir' : meson.current_build_dir()},
  {'name' : 'import_repair', 'sources' : files('test_import_repair.c'), 'args' : [elsa_exe],
   'suites' : ['store', 'integration'], 'timeout' : 300, 'workdir' : meson.current_build_dir()}]
