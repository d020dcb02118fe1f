elsa_sources += files('context.c', 'file.c')
elsa_headers += {'core' : files('context.h', 'file.h')}
