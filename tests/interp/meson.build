elsa_tests += [['interp_combine', files('test_combine.c'), ['unit', 'interp']]]
