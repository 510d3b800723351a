set terminal pngcairo size 800,550 font ",11"
set output "/work/main/docs/figures/perf_tuning_threads.png"
set title "Tuning: one bank evaluation (20 closed-loop runs), wall-clock throughput vs threads\n(measured while other processes loaded the 2 cores: load average about 10)"
set xlabel "threads"; set ylabel "runs per second"
set xrange [0.5:2.5]; set xtics 1; set yrange [0:*]; set grid; set key top left
r1 = system("awk '$1==1{print $2}' /work/main/bench/results/tuning_threads.dat") + 0
plot "/work/main/bench/results/tuning_threads.dat" using 1:2 with linespoints pt 7 ps 1.5 title "measured",      r1*x with lines dt 2 title "ideal (linear)",      "<echo 2 ".sprintf("%g", 1.7*r1) using 1:2 with points pt 2 ps 2 lw 2 lc rgb "red" \
       title "target: 1.7x one thread"
