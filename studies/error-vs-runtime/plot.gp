# Error of E and nu against wall time, one point per sample, kt/kn and path: static (blue) and
# quasi-static (red); filled: kt/kn = 0.5, open: kt/kn = 0; the size grows with the disc count.
# Top: plane strain reading, bottom: plane stress reading. Inputs: csv (the table), png (the
# figure). Usage: see run.sh.
set datafile separator ","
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
sel(p, a) = (strcol(3) eq p && strcol(4) eq a)
col(p) = p eq "static" ? "#1f5fbf" : "#d62728"
pt(a) = a eq "0.5" ? 7 : 6
do for [reading in "plane_strain plane_stress"] {
  ce = reading eq "plane_strain" ? 10 : 12
  do for [q in "E nu"] {
    c = q eq "E" ? ce : ce + 1
    set ylabel (q eq "E" ? "|E / E_converged - 1|" : "|nu - nu_converged|")." (".reading.")"
    set title q.", ".reading." reading"
    plot for [p in "static quasi_static"] for [a in "0.5 0"] \
      csv using (sel(p, a) ? $5 : 1/0):(clip(column(c))):(ps($1)) with points pt pt(a) ps variable \
      lc rgb col(p) title p.", kt/kn = ".a
  }
}
unset multiplot
