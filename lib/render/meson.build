# lib/render: offscreen pictures (OSMesa + libpng, meson option `render`) and
# plots (gnuplot at run time, always built).
osmesa_dep = dependency('osmesa', required : get_option('render'))
png_dep = dependency('libpng', required : get_option('render'))
render_enabled = osmesa_dep.found() and png_dep.found()
if render_enabled
  elsa_deps += declare_dependency(compile_args : ['-DELSA_HAVE_RENDER=1'],
    dependencies : [osmesa_dep, png_dep, dependency('threads')])
endif
elsa_sources += files('image.c', 'font.c', 'colormap.c', 'sheet.c', 'plot.c')
elsa_headers += {'render' : files('image.h', 'colormap.h', 'sheet.h', 'plot.h')}

gnuplot_prog = find_program('gnuplot', required : false)
summary({
  'render (OSMesa, libpng)' : render_enabled,
  'gnuplot for plots (run time)' : gnuplot_prog.found(),
}, section : 'Rendering')
