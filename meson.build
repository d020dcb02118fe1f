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
fs = import('fs')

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
# OpenBLAS (-Dopenblas): elsa keeps its threads to one inside the sparse
# factorizations (linalg/spd.c); without it, any BLAS.
blas_dep = dependency('openblas', required : get_option('openblas'))
if not blas_dep.found()
  blas_dep = dependency('blas')
endif
lapack_dep = dependency('lapack')
hdf5_dep = dependency('hdf5', language : 'c')
openmesh_dep = dependency('openmesh')
# liblbfgs (-Dlbfgs): the L-BFGS baseline solver of the embedder.
lbfgs_dep = dependency('liblbfgs', required : get_option('lbfgs'))
# OpenMP (-Dopenmp): CHOLMOD is built with OpenMP, and elsa needs the
# runtime's API to keep it serial (linalg/spd.c).
openmp_dep = dependency('openmp', required : get_option('openmp'))

# CHOLMOD: by its pkg-config or CMake package (SuiteSparse 7 ships both);
# else (SuiteSparse 5, as Debian 12 has it) by the compiler, with cholmod.h
# where the compiler looks or in a suitesparse folder of an include folder.
cholmod_dep = dependency('CHOLMOD', 'cholmod', modules : ['SuiteSparse::CHOLMOD'],
  required : false)
if not cholmod_dep.found()
  cholmod_libs = [cc.find_library('cholmod'), cc.find_library('suitesparseconfig')]
  suitesparse_inc = []
  if not cc.has_header('cholmod.h')
    foreach dir : [get_option('prefix') / get_option('includedir'), '/usr/local/include',
                   '/usr/include']
      if suitesparse_inc.length() == 0 and fs.is_dir(dir / 'suitesparse') and cc.has_header(
          'cholmod.h', include_directories : include_directories(dir / 'suitesparse'))
        suitesparse_inc = [include_directories(dir / 'suitesparse')]
      endif
    endforeach
    if suitesparse_inc.length() == 0
      error('cholmod.h not found: install libsuitesparse-dev')
    endif
  endif
  cholmod_dep = declare_dependency(dependencies : cholmod_libs,
    include_directories : suitesparse_inc)
endif

cmocka_dep = dependency('cmocka', required : get_option('tests'))

data_dir = get_option('data_dir')
if data_dir == ''
  data_dir = meson.project_source_root() / '..' / 'shared' / 'data'
endif

# Tests: every folder appends its tests to elsa_tests (tests/meson.build
# says how and registers them all).
elsa_tests = []

subdir('lib')
subdir('datasets-synthetic')
subdir('apps')
subdir('analysis')
subdir('notebooks-c')
subdir('tests')

summary({
  'fuzz harnesses' : fuzz_opt.enabled(),
  'LAPACKE' : lapacke_dep.found(),
  'BLAS' : blas_dep.name(),
  'CHOLMOD' : cholmod_dep.found(),
  'HDF5' : hdf5_dep.version(),
  'OpenMesh' : openmesh_dep.version(),
  'liblbfgs' : lbfgs_dep.found(),
  'OpenMP' : openmp_dep.found(),
  'cmocka (tests)' : cmocka_dep.found(),
  'shared data' : data_dir,
}, section : 'Dependencies')
