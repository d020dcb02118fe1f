# libelsa: one folder per module, each adds its sources and headers here.
elsa_sources = []
elsa_headers = {}   # install subfolder -> files
elsa_inc = include_directories('.')
elsa_deps = [m_dep, lapacke_dep, lapack_dep, blas_dep, cholmod_dep, hdf5_dep, openmesh_dep]
if lbfgs_dep.found()
  elsa_deps += lbfgs_dep
endif
if openmp_dep.found()
  elsa_deps += openmp_dep
endif

subdir('core')
subdir('linalg')
subdir('mesh')
subdir('io')
subdir('embed')
subdir('conformal')
subdir('interp')
subdir('store')
subdir('stats')
subdir('procrustes')
subdir('render')

elsa_build_args = ['-DELSA_BUILDING']
if lbfgs_dep.found()
  elsa_build_args += '-DELSA_HAVE_LBFGS=1'
endif
if openmp_dep.found()
  elsa_build_args += '-DELSA_HAVE_OPENMP=1'
endif
if blas_dep.name() == 'openblas'
  elsa_build_args += '-DELSA_HAVE_OPENBLAS=1'
endif

elsa_map = meson.current_source_dir() / 'elsa.map'
elsa_lib = both_libraries('elsa', elsa_sources,
  include_directories : elsa_inc,
  c_args : elsa_build_args,
  cpp_args : elsa_build_args,
  gnu_symbol_visibility : 'inlineshidden',
  dependencies : elsa_deps,
  version : meson.project_version(),
  link_args : ['-Wl,--version-script=' + elsa_map],
  link_depends : elsa_map,
  install : true)

install_headers('elsa.h', subdir : 'elsa')
foreach sub, hdrs : elsa_headers
  install_headers(hdrs, subdir : 'elsa' / sub)
endforeach

# Programs and tests link the static library: one binary, no rpath, and the
# tests may reach hidden helpers.
elsa_dep = declare_dependency(link_with : elsa_lib.get_static_lib(),
  include_directories : elsa_inc,
  dependencies : elsa_deps,
  compile_args : lbfgs_dep.found() ? ['-DELSA_HAVE_LBFGS=1'] : [])

# elsa.pc: Cflags point into include/elsa, where the headers' own includes
# ("core/context.h") resolve, so both <elsa.h> and <elsa/elsa.h> work (in
# the build tree, elsa-uninstalled.pc points at lib/, where lib/elsa/elsa.h
# forwards).  Libs.private carries what libelsa.a needs beyond its
# dependencies: -lm and, for the C++ mesh reader, -lstdc++
# (pkg-config --static).
pkgconfig = import('pkgconfig')
pkgconfig.generate(elsa_lib,
  name : 'elsa',
  description : 'Edge-Length Shape Analysis: statistics of triangle meshes in edge-length space',
  subdirs : ['elsa', '.'],
  libraries_private : ['-lstdc++'])
