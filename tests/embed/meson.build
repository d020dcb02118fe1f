elsa_tests += [['embed_closure', files('test_closure.c'), ['unit', 'embed']]]
