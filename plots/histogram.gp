# histogram.gp: counts of equal-width bins drawn as boxes (`mice prove`'s slack
# histograms).
#
# Inputs (gnuplot variables):
#   data       CSV file, one row per bin: centre,count
#   binwidth   width of a bin
#   out, width, height   the PNG (common.gp)
#   title      picture title
if (!exists("title")) title = ''
set title title
set xlabel 'value'
set ylabel 'count'
set yrange [0:*]
set grid y
set style fill solid 0.6 border lc rgb 'black'
set boxwidth binwidth absolute
plot data using 1:2 with boxes lc rgb '#3182bd' notitle
unset output
