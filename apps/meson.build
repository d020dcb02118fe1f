# The `elsa` program: one dispatcher, one file per command.  cli.c, the
# commands' shared plumbing (exact option matching among it), is a library
# of its own so that analysis programs share it.
elsa_cli_lib = static_library('elsa_cli', files('cli.c'), dependencies : elsa_dep)
elsa_cli_dep = declare_dependency(link_with : elsa_cli_lib,
  include_directories : include_directories('.'), dependencies : elsa_dep)
elsa_cmd_sources = files('cmd_info.c')
elsa_cmd_sources += files('cmd_import.c', 'cmd_export.c', 'cmd_info_store.c')
elsa_cmd_sources += files('cmd_synth.c')
elsa_cmd_sources += files('cmd_procrustes.c')
elsa_cmd_sources += files('cmd_render.c', 'cmd_plot.c')
elsa_cmd_sources += files('cmd_embed.c')
elsa_cmd_sources += files('cmd_interp.c')
elsa_cmd_sources += files('cmd_conformal.c')
elsa_cmd_sources += files('cmd_stats.c', 'cmd_stats_model.c', 'cmd_stats_pairs.c',
  'cmd_stats_retrieval.c')
elsa_exe = executable('elsa', files('main.c') + elsa_cmd_sources,
  dependencies : [elsa_cli_dep, elsa_synth_dep], install : true)
