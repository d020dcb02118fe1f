elsa_sources += files('spd.c')
elsa_headers += {'linalg' : files('spd.h')}
