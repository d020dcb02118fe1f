# io tests: strict mesh files over OpenMesh (real data under $ELSA_DATA is
# used when present, skipped otherwise); sets of one connectivity.
elsa_tests += [{'name' : 'io_mesh_file', 'sources' : files('test_mesh_file.c'),
                'suites' : ['unit']},
               {'name' : 'io_mesh_set', 'sources' : files('test_mesh_set.c'),
                'suites' : ['unit']}]
