# The `elsa` program: one dispatcher, one file per command.
elsa_cmd_sources = files('cli.c', 'cmd_info.c')
elsa_cmd_sources += files('cmd_import.c', 'cmd_export.c', 'cmd_info_store.c')
elsa_cmd_sources += files('cmd_synth.c')
elsa_cmd_sources += files('cmd_procrustes.c')
elsa_cmd_sources += files('cmd_render.c', 'cmd_plot.c')
elsa_cmd_sources += files('cmd_embed.c')
elsa_cmd_sources += files('cmd_interp.c')
elsa_cmd_sources += files('cmd_conformal.c')
elsa_cmd_sources += files('cmd_stats.c', 'cmd_stats_model.c', 'cmd_stats_pairs.c')
elsa_exe = executable('elsa', files('main.c') + elsa_cmd_sources,
  dependencies : [elsa_dep, elsa_synth_dep], install : true)
