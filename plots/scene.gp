# scene.gp: a top-down scene at equal scale, x to the right and y up: rectangles, then
# circles, then arrows (`mice env render`: the navigation layouts of the paper's figure 3).
#
# Inputs (gnuplot variables):
#   data    CSV file of four blocks (separated by two blank lines):
#             0 rectangles  x0,y0,x1,y1,argb,outline
#             1 circles     x,y,radius,argb,outline
#             2 arrows      x0,y0,x1,y1,argb
#           argb: colour 0xAARRGGBB as an integer, AA the transparency (0 opaque);
#           outline 1: draw only the border. A block may be empty.
#   xmin, xmax, ymin, ymax   the view
#   keys    number of legend entries K (0 for none); key_name[K], key_colour[K]
#           ('#rrggbb'): a filled square per entry
#   out, width, height   the PNG (common.gp)
#   title   picture title
if (!exists("title")) title = ''
set title title
set xrange [xmin:xmax]
set yrange [ymin:ymax]
set size ratio -1
set xlabel 'x'
set ylabel 'y'
set grid
set key outside right top

# No legend: empty lists, so that the loop below parses.
if (keys == 0) { array key_name[1] = ['']; array key_colour[1] = ['#000000'] }

# Shapes take their colour and transparency from the data; outlines are 2 pixels wide.
filled(c) = column(c) == 0 ? 1 : NaN
outlined(c) = column(c) == 1 ? 1 : NaN
plot data index 0 using ($1 * filled(6)):2:1:3:2:4:5 with boxxyerror \
       fs solid noborder lc rgb variable notitle, \
     data index 0 using ($1 * outlined(6)):2:1:3:2:4:5 with boxxyerror \
       fs empty lc rgb variable lw 2 notitle, \
     data index 1 using ($1 * filled(5)):2:3:4 with circles \
       fs solid noborder lc rgb variable notitle, \
     data index 1 using ($1 * outlined(5)):2:3:4 with circles fs empty lw 2 \
       lc rgb variable notitle, \
     data index 2 using 1:2:($3 - $1):($4 - $2):5 with vectors lw 2 lc rgb variable notitle, \
     for [k = 1:keys] NaN with boxes fs solid 0.6 lc rgb key_colour[k] title key_name[k]
unset output
