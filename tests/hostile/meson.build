# tests/hostile: crafted bad inputs on the command line (stores made hostile
# by hostile_store through HDF5 itself, text and mesh files written by the
# script), each refused cleanly, none crashing, no input changed.
hostile_store_exe = executable('hostile_store', files('hostile_store.c'),
  dependencies : hdf5_dep)
elsa_tests += [{'name' : 'hostile', 'script' : files('test_hostile.sh'),
  'args' : [elsa_exe.full_path(), hostile_store_exe.full_path()],
  'depends' : [elsa_exe, hostile_store_exe], 'suites' : ['apps', 'integration'],
  'timeout' : 300, 'workdir' : meson.current_build_dir()}]
