# common.gp: the PNG terminal every recipe runs after (the binary sends this text, then
# the recipe's). By hand, from the repository root:
#   gnuplot -e "data='d.csv'; out='d.png'" plots/common.gp plots/heatmap.gp
#
# Inputs: out (PNG file, required), width and height (pixels; default 800 x 600).
if (!exists("width")) width = 800
if (!exists("height")) height = 600
set terminal pngcairo noenhanced size width, height font 'sans,11'
set encoding utf8
set output out
# Every data file is CSV; double-quoted fields may hold commas.
set datafile separator comma
