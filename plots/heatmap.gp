# heatmap.gp: values on a W x H grid of square cells, x to the right and y = 0 at the
# bottom (the orientation of `mice demo`'s text grid, which prints the top row y = H - 1
# first), with optional text in the cells and the teaching marks: hazard cells hatched,
# S in the start cell, G in the goal cell. `mice demo` and `mice cmdp plot-grid` draw the
# gridworld pictures with it.
#
# Inputs (gnuplot variables):
#   data    CSV file, one row per cell: x,y,value,label,mark  (label: text written in the
#           middle of the cell, may be ""; mark: "", "hazard", "start" or "goal")
#   out, width, height   the PNG (common.gp)
#   title   picture title
if (!exists("title")) title = ''

# Grid size and value range from the data.
stats data using 1:2 name 'CELL' nooutput
stats data using 3 name 'VALUE' nooutput
W = CELL_max_x + 1
H = CELL_max_y + 1

# Frame: square cells centred on integer coordinates, a light-to-red palette.
set title title
set xrange [-0.5:W - 0.5]
set yrange [-0.5:H - 0.5]
set size ratio -1
set xlabel 'x'
set ylabel 'y'
set tics out
if (W <= 25) { set xtics 1 }
if (H <= 25) { set ytics 1 }
set palette defined (0 '#ffffcc', 1 '#feb24c', 2 '#f03b20')
if (VALUE_min == VALUE_max) { set cbrange [VALUE_min - 0.5:VALUE_max + 0.5] }
set key below horizontal

# The values, the hatched hazard cells, the cell texts, then S and G in the top-left
# corner of their cells (a cell may carry several marks, space-separated).
mark(m) = strstrt(strcol(5), m) > 0
plot data using 1:2:3 with image notitle, \
     data using (mark('hazard') ? $1 : NaN):2:(0.5):(0.5) with boxxyerror \
       lc rgb '#252525' lw 2 fs transparent pattern 4 border title 'hazard cell (cost)', \
     data using 1:2:4 with labels font ',16' notitle, \
     data using (mark('start') ? $1 - 0.3 : NaN):($2 + 0.3):('S') with labels \
       font 'sans:Bold,14' tc rgb '#08519c' title 'S: start', \
     data using (mark('goal') ? $1 - 0.3 : NaN):($2 + 0.3):('G') with labels \
       font 'sans:Bold,14' tc rgb '#006d2c' title 'G: goal'
unset output
