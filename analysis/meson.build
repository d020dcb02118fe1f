# analysis

# bench_synth: 600 faces of 10k vertices (target: under 30 s)
bench_synth_exe = executable('bench_synth', files('bench_synth.c'),
  dependencies : elsa_synth_dep)
benchmark('synth_faces_600', bench_synth_exe, timeout : 600)

# bench_import: 600 meshes of 11k vertices into a store (target: the
# store costs under 25% on top of parsing)
bench_import_exe = executable('bench_import', files('bench_import.c'),
  dependencies : elsa_dep)
benchmark('store_import_600', bench_import_exe, timeout : 1800,
  env : {'ELSA_DATA' : data_dir})

# bench_interp: 100-frame sequences, full / key frames / vertex / the floor
# (targets: max_rel < 5 %, rms_rel < 0.5 %, 100 frames of 10k vertices < 60 s)
bench_interp_exe = executable('bench_interp', files('bench_interp.c'),
  dependencies : [elsa_synth_dep, elsa_cli_dep], c_args : ['-DBENCH_DATA_DIR="' + data_dir + '"'])
benchmark('interp_sequences', bench_interp_exe, timeout : 1800,
  env : {'ELSA_DATA' : data_dir})

# bench_embed: the embedder at the paper's sizes, Gauss-Newton against the
# L-BFGS baseline in the same run
bench_embed_exe = executable('bench_embed', files('bench_embed.c'),
  dependencies : [elsa_dep, elsa_synth_dep])
benchmark('embed_paper_sizes', bench_embed_exe, timeout : 3600)

# bench_reembed: re-embedding from bending angles perturbed by 0 to 0.05 rad,
# synthetic and real meshes: how many starts come back exact, against L-BFGS
# and the position-space floor
bench_reembed_exe = executable('bench_reembed', files('bench_reembed.c'),
  dependencies : [elsa_dep, elsa_synth_dep])
benchmark('embed_reembed_basins', bench_reembed_exe, timeout : 3600,
  env : {'ELSA_DATA' : data_dir})

# fig11_conformal: spot and a closed-off synthetic face morphing into spheres:
# frames as OBJ, CSV/Markdown per-frame quality, contact sheet.
#   build/analysis/fig11_conformal OUTDIR [STEPS]
fig11_conformal_exe = executable('fig11_conformal', files('fig11_conformal.c'),
  dependencies : elsa_synth_dep)

# bench_gpa: GPA of 600 faces x 11,248 landmarks (time, peak memory) and
# R procGPA against elsa where R runs (target: >= 10x faster, equal results)
bench_gpa_exe = executable('bench_gpa', files('bench_gpa.c'), dependencies : elsa_dep)
benchmark('procrustes_gpa', bench_gpa_exe, timeout : 3600,
  env : {'ELSA_DATA' : data_dir, 'ELSA_SOURCE' : meson.project_source_root()})

# bench_pca: PCA of 600 x 33,538 (ICT) and 600 x 175,000 (synthetic faces)
# through the store against the bare dsyrk + dsyevr in memory.
#   build/analysis/bench_pca [ict|faces|both] [rows] [modes] [vertices]
bench_pca_exe = executable('bench_pca', files('bench_pca.c'),
  dependencies : elsa_synth_dep)
benchmark('stats_pca_600', bench_pca_exe, timeout : 3600,
  env : {'ELSA_DATA' : data_dir})

# The paper's experiments: one program per figure or table, each
#   build/analysis/<prog> OUTDIR
# writes its PNG figures, a CSV of the numbers and OUTDIR/<fig>_summary.md;
# analysis/run_all.sh OUTDIR runs them all and writes OUTDIR/index.md.
figutil_lib = static_library('figutil', files('figutil.c'),
  dependencies : elsa_synth_dep, c_args : ['-DFIG_DATA_DIR="' + data_dir + '"'])
figutil_dep = declare_dependency(link_with : figutil_lib,
  include_directories : include_directories('.'), dependencies : elsa_synth_dep)
analysis_figures = {}
foreach prog : ['fig01_icosahedra', 'fig03_arm', 'fig04_bilinear', 'fig05_barycentric', 'fig12_error_curves', 'fig06_10_expressions', 'fig09_pca_scatter', 'table1_sizes', 'sec6_torus_barrel']
  analysis_figures += {prog : executable(prog, files(prog + '.c'),
    dependencies : figutil_dep)}
endforeach

# bench_real: means, walks and leave-one-out projections of the real pose
# sets, embedded by the default, the plain embedder and the floor
bench_real_exe = executable('bench_real', files('bench_real.c'), dependencies : figutil_dep)
benchmark('embed_real_sets', bench_real_exe, args : ['bench_real_out'], timeout : 3600,
  env : {'ELSA_DATA' : data_dir, 'OPENBLAS_NUM_THREADS' : '1'})

# bench_targets: statistical targets of real size on one core, the default
# against the plain embedder (camel midpoint and sequence, horse-blend mean
# and walk, 58k face midpoint)
bench_targets_exe = executable('bench_targets', files('bench_targets.c'),
  dependencies : figutil_dep)
benchmark('embed_real_targets', bench_targets_exe, args : ['bench_targets_out'], timeout : 3600,
  env : {'ELSA_DATA' : data_dir, 'OPENBLAS_NUM_THREADS' : '1'})

# barbells: the paper's Fig. 7 table (aligned RMS vs scaled edge lengths)
barbells_exe = executable('barbells', files('barbells.c'),
  dependencies : [elsa_dep, elsa_synth_dep])

# bench_intersect: self-intersection counts on 2k..120k synthetic faces and
# the real meshes, one-shot and reused, against brute force up to 8k faces
bench_intersect_exe = executable('bench_intersect', files('bench_intersect.c'),
  dependencies : elsa_synth_dep)
benchmark('mesh_intersect', bench_intersect_exe, timeout : 1800,
  env : {'ELSA_DATA' : data_dir})
