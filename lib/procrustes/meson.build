# lib/procrustes: Procrustes distances, OPA and GPA as Dryden & Mardia and
# R shapes.
elsa_sources += files('set.c', 'distance.c', 'opa.c', 'gpa.c')
elsa_headers += {'procrustes' : files('set.h', 'distance.h', 'opa.h', 'gpa.h')}
