# Error of E and nu against wall time, one point per packing, kt/kn and path: static (blue) and
# quasi-static (red); filled: kt/kn = 0.5, open: kt/kn = 0; the size grows with the disc count.
# Errors against the converged value = the static path's mean over the 16000-disc packings.
# Top: plane-strain reading, bottom: plane-stress reading. Inputs: static, qs (points.csv of the
# two studies), png (the figure). Usage: see run.sh.
set datafile separator ","
set datafile columnheaders
set terminal pngcairo size 1400,1000 font ",11" noenhanced
set output png
set multiplot layout 2,2 title "Elastic constants of random periodic packings (250 to 16000 discs): error against run time (one core)"
set logscale xy
set format y "1e%T"
set xlabel "wall time of the path on a given sample (s)"
set grid
set key inside bottom left box opaque
clip(e) = abs(e) > 1e-6 ? abs(e) : 1e-6
ps(n) = 0.5 + 0.45 * log10(n / 100.0)
col(p) = p eq "static" ? "#1f5fbf" : "#d62728"
pt(a) = a == 0.5 ? 7 : 6
largest = 16000
do for [reading in "plane_strain plane_stress"] {
  do for [q in "E nu"] {
    name = "phi_".q."_".reading
    # converged values per kt/kn
    stats static using (column("n_particles") == largest && column("kt_over_kn") == 0.5 ? column(name) : 1/0) name "C5" nooutput
    stats static using (column("n_particles") == largest && column("kt_over_kn") == 0 ? column(name) : 1/0) name "C0" nooutput
    conv(a) = a == 0.5 ? C5_mean : C0_mean
    err(v, a) = q eq "E" ? v / conv(a) - 1 : v - conv(a)
    set ylabel (q eq "E" ? "|E / E_converged - 1|" : "|nu - nu_converged|")." (".reading.")"
    set title q.", ".reading." reading"
    plot for [a in "0.5 0"] static using (column("kt_over_kn") == a ? column("seconds") : 1/0):(clip(err(column(name), a))):(ps(column("n_particles"))) \
           with points pt pt(a) ps variable lc rgb col("static") title "static, kt/kn = ".a, \
         for [a in "0.5 0"] qs using (column("kt_over_kn") == a ? column("seconds") : 1/0):(clip(err(column(name), a))):(ps(column("n_particles"))) \
           with points pt pt(a) ps variable lc rgb col("quasi_static") title "quasi_static, kt/kn = ".a
  }
}
unset multiplot
