tutorial_exe = executable('tutorial_05', files('main.c'),
  include_directories : tutorial_inc, dependencies : tutorial_deps)
