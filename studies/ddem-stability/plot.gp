# Largest stable kn/Ep against nu_p: measured by bisection (points) and predicted (lines).
# Inputs: csv (the table), png (the figure). Usage: see run.sh.
set datafile separator ","
set terminal pngcairo size 1400,700 font ",11" noenhanced
set output png
set multiplot layout 1,2 title "DDEM strain coupling on a periodic hexagonal cell: largest stable kn/Ep (bisection) vs prediction"
set logscale y
set yrange [0.2:3000]
set xlabel "particle Poisson's ratio nu_p"
set ylabel "largest stable kn/Ep"
set key below box
set grid
do for [plane in "plane_stress plane_strain"] {
  set title plane." particles"
  plot \
    for [a in "0 0.5 1"] csv using (strcol(1) eq "lagged" && strcol(2) eq plane && strcol(3) eq a ? $4 : 1/0):5 \
        with points pt 7 ps 1.2 title "lagged, kt/kn = ".a." (measured)", \
    for [a in "0 0.5 1"] csv using (strcol(1) eq "lagged" && strcol(2) eq plane && strcol(3) eq a ? $4 : 1/0):7 \
        with lines lw 2 title "lagged, kt/kn = ".a." (predicted)", \
    csv using (strcol(1) eq "block_jacobi" && strcol(2) eq plane ? $4 : 1/0):5 with linespoints pt 5 lw 2 \
        title "block_jacobi (stable to the search limit 1000)", \
    csv using (strcol(1) eq "relaxed" && strcol(2) eq plane ? $4 : 1/0):($5*0.8) with linespoints pt 9 lw 2 dt 2 \
        title "relaxed, default beta (x0.8 for visibility; stable to 1000)"
}
unset multiplot
