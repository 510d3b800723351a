set terminal pngcairo size 800,550 font ",11"
set output "/work/main/docs/figures/perf_tuning_threads.png"
set title "Tuning: one bank evaluation (20 closed-loop runs), wall-clock throughput vs threads\n(the 1-minute load average at the start of the run is in the key)"
set xlabel "threads"; set ylabel "runs per second"
set xrange [0.5:2.5]; set xtics 1; set yrange [0:*]; set grid; set key top left noenhanced noenhanced
r1 = system("awk 'NR==1{print $2}' /work/main/bench/results/tuning_threads.dat") + 0
plot for [i=0:1-1] "/work/main/bench/results/tuning_threads.dat" index i using 1:2 \
       with linespoints pt 7 ps 1.5 title word("tuning_threads,_load_average_1.1", i+1), \
     r1*x with lines dt 2 title "ideal (linear, from the first)", \
     "<echo 2 ".sprintf("%g", 1.7*r1) using 1:2 with points pt 2 ps 2 lw 2 lc rgb "red" \
       title "target: 1.7x one thread"
