# Wave-velocity error |c / c_predicted - 1| against wall time, per estimator and receiver kind;
# point size grows with the time-step safety factor. Inputs: csv, png.
set datafile separator ","
set terminal pngcairo size 1200,750 font ",11" noenhanced
set output png
set title "Shear-wave speed error vs run time: refinement 1, 2, 4 (682 to 10912 discs), dt = 0.2 to 0.95 dt_cr, kt/kn = 0.5"
set logscale xy
set xlabel "wall time of the run (s, one core)"
set ylabel "|c / c_predicted - 1|"
set key outside right top box
set grid
set yrange [1e-5:0.1]
sel(e, r) = (strcol(4) eq e && strcol(5) eq r)
ps(s) = 0.6 + 1.5 * s
plot for [e in "peak_to_peak cross_correlation first_arrival"] for [r in "particles bands"] \
  csv using (sel(e, r) ? $11 : 1/0):(($10 > 1e-5) ? $10 : 1e-5):(ps($3)) with points pt (r eq "bands" ? 7 : 6) \
  ps variable title e." (".r.")"
