# The `elsa` program: one dispatcher, one file per command.
elsa_cmd_sources = files('cli.c', 'cmd_info.c')
elsa_exe = executable('elsa', files('main.c') + elsa_cmd_sources,
  dependencies : elsa_dep, install : true)
