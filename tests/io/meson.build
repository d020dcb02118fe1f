# io tests: strict mesh files over OpenMesh (real data under $ELSA_DATA is
# used when present, skipped otherwise); sets of one connectivity.
elsa_tests += [['io_mesh_file', files('test_mesh_file.c'), ['unit']],
               ['io_mesh_set', files('test_mesh_set.c'), ['unit']]]
