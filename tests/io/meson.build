# io tests: strict mesh files over OpenMesh (real data under $ELSA_DATA is
# used when present, skipped otherwise).
elsa_tests += [['io_mesh_file', files('test_mesh_file.c'), ['unit']]]
