# The DDEM table at the seed's porosity 0.1013 (plane-strain reading): Phi_E and Phi_nu against
# kn/Ep for each kt/kn (nu_p = 0.3) and for each nu_p (kt/kn = 0.5), all on a log kn/Ep axis. Inputs: csv (results/tables/phi-ddem.csv), png.
set datafile separator ","
set datafile columnheaders
set terminal pngcairo size 1400,1000 font ",11" noenhanced
set output png
set multiplot layout 2,2 title "DDEM micro-macro functions at porosity 0.1013 (2000 discs, 5 packings per point; plane strain)"
set logscale x
set xlabel "kn / Ep"
set grid
set key outside right top box
# The table varies nu_p fastest; rows(a, nu) keeps one curve's rows (with the header line) so
# that they join as a line. Axis columns come first, in canonical order: porosity, kt_over_kn,
# kn_over_ep, nu_p.
rows(a, nu) = sprintf("< awk -F, 'NR == 2 || ($1 == 0.1013 && $2 == %s && $4 == %s)' '%s'", a, nu, csv)
set ylabel "Phi_E = E / kn"
set title "Phi_E, nu_p = 0.3"
plot for [a in "0 0.25 0.5 0.75 1"] rows(a, "0.3") using "kn_over_ep":"phi_E_plane_strain" with linespoints pt 7 ps 0.7 title "kt/kn = ".a
set ylabel "Phi_nu = nu"
set title "Phi_nu, nu_p = 0.3"
plot for [a in "0 0.25 0.5 0.75 1"] rows(a, "0.3") using "kn_over_ep":"phi_nu_plane_strain" with linespoints pt 7 ps 0.7 title "kt/kn = ".a
set title "Phi_nu, kt/kn = 0.5: nu climbs towards nu_p as the particles soften"
plot for [nu in "0 0.1 0.2 0.3 0.4 0.49"] rows("0.5", nu) using "kn_over_ep":"phi_nu_plane_strain" with linespoints pt 7 ps 0.7 title "nu_p = ".nu
set title "Phi_E, kt/kn = 0.5"
set logscale y
set ylabel "Phi_E = E / kn"
plot for [nu in "0 0.1 0.2 0.3 0.4 0.49"] rows("0.5", nu) using "kn_over_ep":"phi_E_plane_strain" with linespoints pt 7 ps 0.7 title "nu_p = ".nu
unset multiplot
