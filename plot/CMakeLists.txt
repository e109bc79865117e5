# hjc::plot: pictures of value functions (.h5) through PLplot: a 2-D slice of
# V as a heat map with V = 0, the spec's predicates, traces and an overlay; a
# 1-D V as a line plot. PNG, SVG, PDF (PLplot's cairo drivers). Linked by the
# `hjc` executable (`hjc plot`); not part of the installed hjc::hjc library,
# so embedding programs do not need PLplot.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot-c++ plplot)

add_library(hjc_plot
  figure.cpp
  legend_layout.cpp
  plot.cpp
  render.cpp
)
add_library(hjc::plot ALIAS hjc_plot)
target_include_directories(hjc_plot PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(hjc_plot PUBLIC hjc::behaviour hjc::compiler fmt::fmt PRIVATE PkgConfig::PLPLOT)
hjc_set_warnings(hjc_plot)
