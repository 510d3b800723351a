set terminal pngcairo size 800,550 font ",11"
set output "/work/main/docs/figures/perf_identification_scaling.png"
set title "Output-error identification vs log length (synthetic 100 Hz log)"
set xlabel "log length [s]"; set ylabel "time [s]"
set logscale xy; set grid; set key top left
set xrange [5:7200]
# linear reference through the 600 s point
t600 = system("awk '$1==600{print $3/1000}' /work/main/bench/results/identification_scaling.dat") + 0
plot "/work/main/bench/results/identification_scaling.dat" using 1:($2/1000) with linespoints pt 7 title "wall clock",      "/work/main/bench/results/identification_scaling.dat" using 1:($3/1000) with linespoints pt 5 title "CPU",      t600*x/600 with lines dt 2 title "linear (through 600 s, CPU)",      10 with lines lc rgb "red" dt 3 title "target: 1 h in < 10 s"
