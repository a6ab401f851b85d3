# curves.gp: curves with shaded bands and dashed reference lines, in one or more panels
# stacked top to bottom. `mice plot` (return row, cost row with the limit, estimation-error
# row: the paper's figures 4, 5 and 6), the tabular training and convergence pictures and
# `mice prove`'s theorem-3 curves use it.
#
# Inputs (gnuplot variables; the binary sets them, see plots/README.md):
#   data      CSV file, one block per series (blocks separated by two blank lines, a
#             '# name' line first), rows x,y,low,high (low = high = y: no band)
#   out, width, height   the PNG (common.gp)
#   title     title over all panels ('' for none)
#   key       arguments of `set key` (default 'outside right top')
#   panels    number of panels P, and per panel p = 1..P:
#     panel_title[p], panel_xlabel[p], panel_ylabel[p]   texts
#     panel_logx[p], panel_logy[p]                       1 for a logarithmic axis
#     panel_first[p], panel_last[p]                      its series: blocks first..last (from 1)
#     ref_first[p], ref_last[p]                          its reference lines (last < first: none)
#   series_name[k], series_points[k]   legend entry of block k; 1 to mark its points
#   ref_y[r], ref_name[r]               height and legend entry of reference line r
if (!exists("key")) key = 'outside right top'
if (!exists("title")) title = ''

set multiplot layout panels, 1 title title
do for [p = 1:panels] {
  # Axes of this panel.
  set title panel_title[p]
  set xlabel panel_xlabel[p]
  set ylabel panel_ylabel[p]
  set grid
  eval 'set key '.key
  unset logscale
  if (panel_logx[p]) { set logscale x }
  if (panel_logy[p]) { set logscale y }
  # Bands first (shaded, the curve's colour, no legend entry), then the curves, then the
  # dashed reference lines.
  a = panel_first[p]
  b = panel_last[p]
  # An empty range of reference lines as 1..0 (gnuplot reads ref_name[first] even then).
  none = ref_last[p] < ref_first[p]
  r0 = none ? 1 : ref_first[p]
  r1 = none ? 0 : ref_last[p]
  plot for [k = a:b] data index (k - 1) using 1:3:4 with filledcurves \
         fs transparent solid 0.2 noborder lc (k - a + 1) notitle, \
       for [k = a:b] data index (k - 1) using 1:2 with linespoints \
         pt (series_points[k] ? k - a + 1 : -1) lw 2 lc (k - a + 1) title series_name[k], \
       for [r = r0:r1] ref_y[r] with lines dt 2 lw 2 lc rgb 'black' \
         title ref_name[r]
}
unset multiplot
unset output
