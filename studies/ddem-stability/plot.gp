# Largest stable kn/Ep against nu_p: measured by bisection (points) and predicted (lines).
# Inputs: csv (the study table: ddem study ... table.csv), png (the figure). Usage: see run.sh.
# The table's rows vary the strain scheme fastest; rows(scheme, plane) keeps one scheme and
# plane (with the header line) so that each kt/kn's rows are consecutive and join as a line.
set datafile separator ","
set datafile columnheaders
set terminal pngcairo size 1400,700 font ",11" noenhanced
set output png
set multiplot layout 1,2 title "DDEM strain coupling on a periodic hexagonal cell: largest stable kn/Ep (bisection) vs prediction"
set logscale y
set yrange [0.2:3000]
set xlabel "particle Poisson's ratio nu_p"
set ylabel "largest stable kn/Ep"
set key below box
set grid
rows(scheme, plane) = sprintf("< (sed -n 2p '%s'; grep ',%s,%s,' '%s')", csv, plane, scheme, csv)
kt(a) = column("kt_over_kn") == a ? column("nu_p") : 1/0
do for [plane in "plane_stress plane_strain"] {
  set title plane." particles"
  plot \
    for [a in "0 0.5 1"] rows("lagged", plane) using (kt(a)):"largest_stable_kn_over_ep" \
        with points pt 7 ps 1.2 title "lagged, kt/kn = ".a." (measured)", \
    for [a in "0 0.5 1"] rows("lagged", plane) using (kt(a)):"predicted_kn_over_ep" \
        with lines lw 2 title "lagged, kt/kn = ".a." (predicted)", \
    rows("block_jacobi", plane) using "nu_p":"largest_stable_kn_over_ep" with points pt 5 ps 1.2 \
        title "block_jacobi (stable to the search limit 1000)", \
    rows("relaxed", plane) using "nu_p":(column("largest_stable_kn_over_ep")*0.8) with points pt 9 ps 1.2 \
        title "relaxed, default beta (x0.8 for visibility; stable to 1000)"
}
unset multiplot
