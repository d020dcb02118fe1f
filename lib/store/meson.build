# lib/store: the HDF5 shape-space store (DESIGN.md section 5).
elsa_sources += files('store.c', 'create.c', 'open.c', 'commit.c', 'rows.c', 'names.c',
                      'import.c', 'labels.c', 'results.c', 'reader.c', 'stripes.c', 'fletcher.c',
                      'source.c')
elsa_headers += {'store' : files('store.h')}
elsa_deps += dependency('threads')   # reader.c parses meshes ahead in a thread
