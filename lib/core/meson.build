elsa_sources += files('context.c')
elsa_headers += {'core' : files('context.h')}
