# tests/fuzz: libFuzzer harnesses of every reader elsa owns (-Dfuzz=enabled,
# clang).  Each harness is a program: run it on a corpus folder to fuzz, or
# on files to replay them.  `meson test -C BUILD --suite fuzz` replays the
# seeds and the regressions (every input that once crashed); `ninja -C BUILD
# fuzz-short` runs each harness group for about a minute (CI), `fuzz-long`
# for FUZZ_SECONDS (default 600) per harness.
fuzz_cmds_lib = static_library('elsa_fuzz_cmds', elsa_cmd_sources,
  dependencies : [elsa_cli_dep, elsa_synth_dep])
fuzz_harnesses = ['mesh', 'store', 'labels', 'numbers', 'list', 'scalars', 'coeffs']
fuzz_exes = []
foreach h : fuzz_harnesses
  exe = executable('fuzz_' + h, files('fuzz_' + h + '.c'),
    include_directories : include_directories('../../apps'),
    link_with : fuzz_cmds_lib, dependencies : [elsa_cli_dep, elsa_synth_dep, hdf5_dep],
    c_args : ['-fsanitize=fuzzer', '-Wno-missing-prototypes'],
    link_args : ['-fsanitize=fuzzer'])
  fuzz_exes += exe
  elsa_tests += [{'name' : 'fuzz_replay_' + h, 'script' : files('run.sh'),
    'args' : ['replay', meson.current_build_dir(), meson.current_source_dir(), h],
    'depends' : exe, 'suites' : ['fuzz'], 'env' : environment(), 'timeout' : 300,
    'workdir' : meson.project_build_root()}]
endforeach
run_target('fuzz-short', command : [find_program('sh'), files('run.sh'), 'groups',
  meson.current_build_dir(), meson.current_source_dir(), '60'], depends : fuzz_exes)
run_target('fuzz-long', command : [find_program('sh'), files('run.sh'), 'long',
  meson.current_build_dir(), meson.current_source_dir()], depends : fuzz_exes)
