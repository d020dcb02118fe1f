# test_intersect checks the exact predicates against GMP's rationals when
# libgmp-dev is there (those checks skip with a message otherwise).
gmp_lib = cc.find_library('gmp', required : false)
gmp_test_dep = []
if gmp_lib.found() and cc.has_header('gmp.h')
  gmp_test_dep = [declare_dependency(dependencies : gmp_lib, compile_args : ['-DELSA_TEST_GMP=1'])]
endif
elsa_tests += [['mesh_topology', files('test_topology.c'), ['unit']],
  ['mesh_geometry', files('test_geometry.c'), ['unit']],
  ['mesh_manifold', files('test_manifold.c'), ['unit']],
  ['mesh_intersect', files('test_intersect.c'), ['unit'], 120, gmp_test_dep]]
