elsa_tests += [['linalg_spd', files('test_spd.c'), ['unit']]]
