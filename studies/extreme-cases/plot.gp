# The extreme-case sweep: measured largest stable dt over the reported dt_cr for every case,
# by study (sample and model); 1 is the reported critical step, 0.8 the default.
# Inputs: csv (results/stability/extreme-cases.csv), png.
set datafile separator ","
set datafile columnheaders
set terminal pngcairo size 1200,700 font ",11" noenhanced
set output png
set title "Measured stability limit / reported dt_cr (>= 1: the reported step is safe); rejected cases (lagged above its kn/Ep limit) are not plotted"
set xlabel "case (rows of extreme-cases.csv)"
set ylabel "largest stable dt / dt_cr"
set yrange [0:2.1]
set grid
set key outside right top box
set arrow from graph 0, first 1 to graph 1, first 1 nohead lc rgb "black" dt 2
set arrow from graph 0, first 0.8 to graph 1, first 0.8 nohead lc rgb "red" dt 3
studies = "dem-hex dem-random dem-seed ddem-hex ddem-random ddem-seed"
plot for [s in studies] csv using ($0):(strcol("study") eq s ? column("measured_over_reported") : 1/0) with points pt 7 ps 0.8 title s
