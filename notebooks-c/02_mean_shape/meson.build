tutorial_exe = executable('tutorial_02', files('main.c'),
  include_directories : tutorial_inc, dependencies : tutorial_deps)
