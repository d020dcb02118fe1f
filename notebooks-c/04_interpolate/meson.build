tutorial_exe = executable('tutorial_04', files('main.c'),
  include_directories : tutorial_inc, dependencies : tutorial_deps)
