elsa_sources += files('combine.c', 'path.c', 'clamp.c', 'sequence.c')
elsa_headers += {'interp' : files('combine.h', 'path.h', 'clamp.h', 'sequence.h')}
