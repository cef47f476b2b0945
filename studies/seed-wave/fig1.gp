# Fig. 1 of the seed paper: y-displacement vectors of the discs at four times.
# Inputs: dir (a ddem run folder with snapshot_000{0..3}.csv), png (output).
set datafile separator ","
set terminal pngcairo size 1400,900 font ",11" noenhanced
set output png
scale = 20.0   # displacement magnification (vectors of 2A = 0.02 mm drawn 0.4 mm long)
set multiplot layout 4,1 title sprintf("Shear pulse, DEM, kt/kn = 0: y-displacement vectors (x%g)", scale)
set xrange [0:16.5]
set yrange [-0.3:2.5]
set size ratio -1
unset key
times = "0 6.04e-6 1.175e-5 1.47e-5"
do for [k=0:3] {
  set title sprintf("t = %s s", word(times, k + 1))
  if (k == 3) { set xlabel "x (mm)" } else { unset xlabel }
  set ylabel "y (mm)"
  plot sprintf("%s/snapshot_%04d.csv", dir, k) every ::2 using ($1*1e3):($2*1e3):(0):($5*1e3*scale) \
       with vectors nohead lw 1.2 lc rgb "#1f4e9c"
}
unset multiplot
