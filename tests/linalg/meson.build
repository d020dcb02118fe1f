elsa_tests += [{'name' : 'linalg_spd', 'sources' : files('test_spd.c'), 'suites' : ['unit']}]
