# test_intersect checks the exact predicates against GMP's rationals when
# libgmp-dev is there (those checks skip with a message otherwise).
gmp_lib = cc.find_library('gmp', required : false)
gmp_test_dep = []
if gmp_lib.found() and cc.has_header('gmp.h')
  gmp_test_dep = [declare_dependency(dependencies : gmp_lib, compile_args : ['-DELSA_TEST_GMP=1'])]
endif
elsa_tests += [{'name' : 'mesh_topology', 'sources' : files('test_topology.c'), 'suites' : ['unit']},
  {'name' : 'mesh_geometry', 'sources' : files('test_geometry.c'), 'suites' : ['unit']},
  {'name' : 'mesh_manifold', 'sources' : files('test_manifold.c'), 'suites' : ['unit']},
  {'name' : 'mesh_intersect', 'sources' : files('test_intersect.c'), 'suites' : ['unit'],
   'deps' : gmp_test_dep}]
