# Fig. 2 of the seed paper: shear-wave velocity against kt/kn, numerical beside analytical.
# Inputs: csv (ddem wave-sweep output), png (output), optional wave ("shear" or "longitudinal"),
# optional table (kt_over_kn,c from the DEM table; studies/seed-wave/run.sh makes it).
if (!exists("wave")) wave = "shear"
modulus = (wave eq "shear") ? "C66" : "C11"
set datafile separator ","
set terminal pngcairo size 1100,700 font ",11" noenhanced
set output png
set title sprintf("%s-wave velocity in the 682-disc strip: measured (4 receiver pairs) vs continuum prediction", wave)
set xlabel "kt/kn"
set ylabel (wave eq "shear") ? "c_s (m/s)" : "c_l (m/s)"
set key left top box
set grid
sel(e, r) = (strcol(2) eq e && strcol(3) eq r)
# The prediction is repeated on each kt/kn's 9 rows (6 pair estimators, 3 strip fits): take
# every 9th row for the lines. `table` (optional): the DEM table's speed at the seed porosity.
plot csv every 9::1 using 1:7 with lines lw 3 lc rgb "black" \
         title sprintf("continuum: sqrt(%s / rho) of the strip (Eq. 1, plane-strain reading)", modulus), \
     csv every 9::1 using 1:8 with lines lw 2 dt 2 lc rgb "gray40" \
         title "kinematic (uniform-strain) estimate", \
     csv using 1:(sel("peak_to_peak", "particles") ? $4 : 1/0):5 with yerrorbars pt 7 ps 1.3 lc rgb "#c0392b" \
         title "peak-to-peak, single particles (the seed's method), mean +- sd of 4 pairs", \
     csv using ($1+0.008):(sel("peak_to_peak", "bands") ? $4 : 1/0) with points pt 5 ps 1.1 lc rgb "#2e86c1" \
         title "peak-to-peak, band receivers", \
     csv using ($1-0.008):(sel("cross_correlation", "bands") ? $4 : 1/0) with points pt 9 ps 1.2 lc rgb "#27ae60" \
         title "cross-correlation, band receivers", \
     csv using ($1+0.016):(sel("first_arrival", "bands") ? $4 : 1/0) with points pt 13 ps 1.2 lc rgb "#8e44ad" \
         title "first arrival (10 %), band receivers", \
     csv using ($1-0.016):(sel("first_arrival", "strip_fit") ? $4 : 1/0):5 with yerrorbars pt 11 ps 1.3 lc rgb "#d35400" \
         title "strip fit of first arrivals over 16 bands (+- its standard error)", \
     (exists("table") ? table : "/dev/null") using 1:2 with lines lw 2 dt 4 lc rgb "#16a085" \
         title "the paper's analytical curve: Eq. 1 with Phi_E, Phi_nu of the DEM table at porosity 0.1013"
