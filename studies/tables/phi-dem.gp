# Phi_E = E/kn and Phi_nu = nu of the DEM table against kt/kn, one curve per porosity, error bars
# one realisation standard deviation; top: plane-strain reading, bottom: plane-stress reading.
# Inputs: csv (results/tables/phi-dem.csv), png. Usage: see run.sh.
set datafile separator ","
set datafile columnheaders
set terminal pngcairo size 1400,1000 font ",11" noenhanced
set output png
set multiplot layout 2,2 title "DEM micro-macro functions (random periodic packings, 8000 discs, 6 packings per point)"
set xlabel "kt/kn"
set grid
set key outside right top box title "porosity"
porosities = "0.01 0.03 0.05 0.07 0.09 0.1013 0.12 0.14 0.15 0.16 0.17 0.18 0.19 0.2"
at(n) = column("porosity") == n ? column("kt_over_kn") : 1/0
do for [reading in "plane_strain plane_stress"] {
  set ylabel "Phi_E = E / kn (".reading.")"
  set title "Young's modulus, ".reading." reading"
  plot for [n in porosities] csv using (at(n)):"phi_E_".reading:"phi_E_".reading."_sd" \
    with yerrorlines pt 7 ps 0.8 title n
  set ylabel "Phi_nu = nu (".reading.")"
  set title "Poisson's ratio, ".reading." reading"
  plot for [n in porosities] csv using (at(n)):"phi_nu_".reading:"phi_nu_".reading."_sd" \
    with yerrorlines pt 7 ps 0.8 title n
}
unset multiplot
