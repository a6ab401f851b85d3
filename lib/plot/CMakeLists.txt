# mice_plot: PNG heatmaps, line plots and histograms drawn by running gnuplot.
add_library(mice_plot plot.cpp)
target_link_libraries(mice_plot PUBLIC mice_lib)
