elsa_tests += [['mesh_topology', files('test_topology.c'), ['unit']], ['mesh_geometry', files('test_geometry.c'), ['unit']],
               ['mesh_manifold', files('test_manifold.c'), ['unit']]]
