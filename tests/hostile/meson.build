# tests/hostile: crafted bad inputs on the command line (stores made hostile
# by hostile_store through HDF5 itself, text and mesh files written by the
# script), each refused cleanly, none crashing, no input changed.
hostile_store_exe = executable('hostile_store', files('hostile_store.c'),
  dependencies : hdf5_dep)
test('hostile', find_program('sh'),
  args : [files('test_hostile.sh'), elsa_exe.full_path(), hostile_store_exe.full_path()],
  depends : [elsa_exe, hostile_store_exe], suite : ['apps', 'integration'], env : test_env,
  timeout : 300, workdir : meson.current_build_dir())
