# Wave-velocity error |c / c_predicted - 1| against wall time, per estimator and receiver kind;
# point size grows with the time-step safety factor. Inputs: csv (points.csv of waves.json), png.
set datafile separator ","
set datafile columnheaders
set terminal pngcairo size 1200,750 font ",11" noenhanced
set output png
set title "Shear-wave speed error vs run time: refinement 1, 2, 4 (682 to 10912 discs), dt = 0.2 to 0.95 dt_cr, kt/kn = 0.5"
set logscale xy
set xlabel "wall time of the run (s, one core)"
set ylabel "|c / c_predicted - 1|"
set key outside right top box
set grid
set yrange [1e-5:0.1]
ps(s) = 0.6 + 1.5 * s
e(name) = abs(column(name)) > 1e-5 ? abs(column(name)) : 1e-5
plot for [est in "peak_to_peak cross_correlation first_arrival"] for [r in "particles bands"] \
  csv using "seconds":(e("error_".est."_".r)):(ps(column("safety"))) with points pt (r eq "bands" ? 7 : 6) \
  ps variable title est." (".r.")"
