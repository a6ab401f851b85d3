# lib/plot: PNG output through the gnuplot recipes (runs gnuplot; skips when it is not
# installed) and the recipes embedded in the binary against plots/*.gp.
mice_add_test_suite(test_plot integration SOURCES test_plot.cpp LIBS mice_plot)
