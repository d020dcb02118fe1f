project('elsa', ['c', 'cpp'],
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 1.0.0',
  default_options : ['c_std=c17', 'cpp_std=c++17', 'warning_level=2',
                     'buildtype=release', 'b_ndebug=if-release'])

cc = meson.get_compiler('c')
cxx = meson.get_compiler('cpp')

add_project_arguments(cc.get_supported_arguments(
  '-D_DEFAULT_SOURCE', '-D_POSIX_C_SOURCE=200809L', '-Wshadow', '-Wstrict-prototypes',
  '-Wmissing-prototypes', '-Wno-unused-parameter'), language : 'c')
add_project_arguments('-DELSA_VERSION="' + meson.project_version() + '"',
  language : ['c', 'cpp'])

m_dep = cc.find_library('m')

# libFuzzer harnesses (tests/fuzz): the whole build gets coverage
# instrumentation; the harnesses link libFuzzer's main.
fuzz_opt = get_option('fuzz')
if fuzz_opt.enabled()
  if cc.get_id() != 'clang' or cxx.get_id() != 'clang'
    error('-Dfuzz=enabled needs clang: CC=clang CXX=clang++ meson setup ...')
  endif
  add_project_arguments('-fsanitize=fuzzer-no-link', language : ['c', 'cpp'])
  add_project_link_arguments('-fsanitize=fuzzer-no-link', language : ['c', 'cpp'])
endif

# --- dependencies, all from Debian packages -------------------------------
lapacke_dep = dependency('lapacke')
blas_dep = dependency('openblas', required : false)
if not blas_dep.found()
  blas_dep = dependency('blas')
endif
lapack_dep = dependency('lapack')
hdf5_dep = dependency('hdf5', language : 'c')
openmesh_dep = dependency('openmesh')
lbfgs_dep = dependency('liblbfgs', required : false)

# Debian 12 ships no pkg-config file for CHOLMOD: find it by hand.
suitesparse_inc = include_directories('/usr/include/suitesparse')
cholmod_lib = cc.find_library('cholmod')
suitesparseconfig_lib = cc.find_library('suitesparseconfig')
if not cc.has_header('cholmod.h', include_directories : suitesparse_inc)
  error('cholmod.h not found: install libsuitesparse-dev')
endif
cholmod_dep = declare_dependency(dependencies : [cholmod_lib, suitesparseconfig_lib],
  include_directories : suitesparse_inc)

cmocka_dep = dependency('cmocka', required : get_option('tests'))

data_dir = get_option('data_dir')
if data_dir == ''
  data_dir = meson.project_source_root() / '..' / 'shared' / 'data'
endif

subdir('lib')
subdir('datasets-synthetic')
subdir('apps')
subdir('analysis')
if cmocka_dep.found()
  subdir('tests')
endif
subdir('notebooks-c')
if fuzz_opt.enabled()
  subdir('tests/fuzz')
endif

summary({
  'fuzz harnesses' : fuzz_opt.enabled(),
  'LAPACKE' : lapacke_dep.found(),
  'BLAS' : blas_dep.name(),
  'CHOLMOD' : cholmod_lib.found(),
  'HDF5' : hdf5_dep.version(),
  'OpenMesh' : openmesh_dep.version(),
  'liblbfgs' : lbfgs_dep.found(),
  'cmocka (tests)' : cmocka_dep.found(),
  'shared data' : data_dir,
}, section : 'Dependencies')
