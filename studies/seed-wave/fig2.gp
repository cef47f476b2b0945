# Fig. 2 of the seed paper: shear-wave velocity against kt/kn, numerical beside analytical.
# Inputs: csv (table.csv of the study studies/seed-wave/fig2-WAVE.json), png (output), optional
# wave ("shear" or "longitudinal"), optional table (kt_over_kn,c from the DEM table;
# studies/seed-wave/run.sh makes it), kn and rho_p (the study's material; defaults below).
# The table's speeds are over sqrt(kn / rho), rho = rho_p (1 - porosity) of the built sample.
if (!exists("wave")) wave = "shear"
if (!exists("kn")) kn = 1e10
if (!exists("rho_p")) rho_p = 2000
modulus = (wave eq "shear") ? "C66" : "C11"
set datafile separator ","
set datafile columnheaders
set terminal pngcairo size 1100,700 font ",11" noenhanced
set output png
set title sprintf("%s-wave velocity in the 682-disc strip: measured (4 receiver pairs) vs continuum prediction", wave)
set xlabel "kt/kn"
set ylabel (wave eq "shear") ? "c_s (m/s)" : "c_l (m/s)"
set key right bottom box
set grid
set xrange [-0.05:1.05]
ms(name) = column(name . "_over_sqrt_kn_rho") * sqrt(kn / (rho_p * (1 - column("porosity"))))
plot csv using "kt_over_kn":(ms("c_predicted")) with lines lw 3 lc rgb "black" \
         title sprintf("continuum: sqrt(%s / rho) of the strip (Eq. 1, plane-strain reading)", modulus), \
     csv using "kt_over_kn":(ms("c_kinematic")) with lines lw 2 dt 2 lc rgb "gray40" \
         title "kinematic (uniform-strain) estimate", \
     csv using "kt_over_kn":(ms("c_peak_to_peak_particles")):(ms("sd_peak_to_peak_particles")) \
         with yerrorbars pt 7 ps 1.3 lc rgb "#c0392b" \
         title "peak-to-peak, single particles (the seed's method), mean +- sd of 4 pairs", \
     csv using ($1+0.008):(ms("c_peak_to_peak_bands")) with points pt 5 ps 1.1 lc rgb "#2e86c1" \
         title "peak-to-peak, band receivers", \
     csv using ($1-0.008):(ms("c_cross_correlation_bands")) with points pt 9 ps 1.2 lc rgb "#27ae60" \
         title "cross-correlation, band receivers", \
     csv using ($1+0.016):(ms("c_first_arrival_bands")) with points pt 13 ps 1.2 lc rgb "#8e44ad" \
         title "first arrival (10 %), band receivers", \
     csv using ($1-0.016):(ms("c_strip_fit_first_arrival")):(ms("se_strip_fit_first_arrival")) \
         with yerrorbars pt 11 ps 1.3 lc rgb "#d35400" \
         title "strip fit of first arrivals over 16 bands (+- its standard error)", \
     (exists("table") ? table : "/dev/null") using 1:2 with lines lw 2 dt 4 lc rgb "#16a085" \
         title "the paper's analytical curve: Eq. 1 with Phi_E, Phi_nu of the DEM table at porosity 0.1013"
