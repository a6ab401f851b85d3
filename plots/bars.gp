# bars.gp: bars from zero with error bars, names under the bars (the section-4.1
# underestimation bars of `mice cmdp underestimation` and `mice demo`: the paper's
# figure 2 on a tabular model).
#
# Inputs (gnuplot variables):
#   data    CSV file, one row per bar: index,value,low,high,name (index 0, 1, ...)
#   out, width, height   the PNG (common.gp)
#   title, ylabel        texts
if (!exists("title")) title = ''
if (!exists("ylabel")) ylabel = ''

# The y range holds zero (where the bars start) and every interval, with a margin.
stats data using 3 name 'LOW' nooutput
stats data using 4 name 'HIGH' nooutput
lo = LOW_min < 0 ? LOW_min : 0
hi = HIGH_max > 0 ? HIGH_max : 0
margin = hi > lo ? 0.05 * (hi - lo) : 1
set title title
set ylabel ylabel
set grid y
set xrange [-0.6:LOW_records - 0.4]
set yrange [lo - margin:hi + margin]
set xzeroaxis lt -1
set style fill solid 0.6 border lc rgb 'black'
set boxwidth 0.6 absolute
plot data using 1:2:xtic(5) with boxes lc rgb '#3182bd' notitle, \
     data using 1:2:3:4 with yerrorbars lc rgb 'black' lw 2 pt 7 notitle
unset output
