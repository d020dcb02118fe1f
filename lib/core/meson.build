elsa_sources += files('context.c', 'file.c', 'rng.c')
elsa_headers += {'core' : files('context.h', 'file.h', 'rng.h')}
