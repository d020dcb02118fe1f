elsa_tests += [['embed_closure', files('test_closure.c'), ['unit', 'embed']],
               ['embed_embedder', files('test_embed.c'), ['unit', 'embed'], 300],
               ['embed_holonomy', files('test_holonomy.c'), ['unit', 'embed'], 300]]
