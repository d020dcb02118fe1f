elsa_tests += [['core_context', files('test_context.c'), ['unit']]]
