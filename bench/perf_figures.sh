#!/usr/bin/env bash
# Scaling benchmarks and the figures of docs/performance.md:
#   docs/figures/perf_identification_scaling.png  identification time vs log length (100 Hz)
#   docs/figures/perf_tuning_threads.png          tuning bank throughput vs threads
# Usage: bench/perf_figures.sh [--plot-only] [BUILD_DIR]. Writes the raw benchmark JSON, the .dat
# and the gnuplot scripts to bench/results/. --plot-only: no benchmark runs, plot from every
# bench/results/*.json already there (by benchmark name).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(dirname "$here")"
plot_only=0
if [[ "${1:-}" == "--plot-only" ]]; then plot_only=1; shift; fi
build="${1:-$repo/build-perf}"
bench="$build/bin/phri_bench"
out="$here/results"
fig="$repo/docs/figures"
mkdir -p "$out" "$fig"

if [[ $plot_only == 0 ]]; then
  "$bench" --benchmark_filter='BM_IdentifySynthetic100Hz/seconds:[0-9]+/multisine:0/cvodes:0$' \
    --benchmark_out="$out/identification_scaling.json" --benchmark_out_format=json
  "$bench" --benchmark_filter='BM_TuningBankEvaluation' \
    --benchmark_out="$out/tuning_threads.json" --benchmark_out_format=json
fi

# seconds  real_ms  cpu_ms  samples
jq -rs '[.[].benchmarks[] | select(.name | test("BM_IdentifySynthetic100Hz/seconds:[0-9]+(/multisine:0/cvodes:0)?$"))]
        | sort_by(.samples) | .[] | [(.name | capture("seconds:(?<s>[0-9]+)").s), .real_time,
        .cpu_time, .samples] | @tsv' "$out"/*.json > "$out/identification_scaling.dat"
# threads  runs_per_s  real_ms  cpu_ms, one block (two blank lines apart) per result file
: > "$out/tuning_threads.dat"
tuning_titles=()
for f in "$out"/*.json; do
  rows=$(jq -r '[.benchmarks[] | select(.name | startswith("BM_TuningBankEvaluation"))]
         | sort_by(.threads) | .[] | [.threads, .runs_per_s, .real_time, .cpu_time] | @tsv' "$f")
  [[ -n "$rows" ]] || continue
  load=$(jq -r '.context.load_avg[0] | . * 10 | round / 10' "$f")
  printf '%s\n\n\n' "$rows" >> "$out/tuning_threads.dat"
  tuning_titles+=("$(basename "$f" .json), load average $load")
done
cat > "$out/identification_scaling.gp" <<GP
set terminal pngcairo size 800,550 font ",11"
set output "$fig/perf_identification_scaling.png"
set title "Output-error identification vs log length (synthetic 100 Hz log)"
set xlabel "log length [s]"; set ylabel "time [s]"
set logscale xy; set grid; set key top left
set xrange [5:7200]
# linear reference through the 600 s point
t600 = system("awk '\$1==600{print \$3/1000}' $out/identification_scaling.dat") + 0
plot "$out/identification_scaling.dat" using 1:(\$2/1000) with linespoints pt 7 title "wall clock", \
     "$out/identification_scaling.dat" using 1:(\$3/1000) with linespoints pt 5 title "CPU", \
     t600*x/600 with lines dt 2 title "linear (through 600 s, CPU)", \
     10 with lines lc rgb "red" dt 3 title "target: 1 h in < 10 s"
GP
gnuplot "$out/identification_scaling.gp"

cat > "$out/tuning_threads.gp" <<GP
set terminal pngcairo size 800,550 font ",11"
set output "$fig/perf_tuning_threads.png"
set title "Tuning: one bank evaluation (20 closed-loop runs), wall-clock throughput vs threads\n(the 1-minute load average at the start of the run is in the key)"
set xlabel "threads"; set ylabel "runs per second"
set xrange [0.5:2.5]; set xtics 1; set yrange [0:*]; set grid; set key top left noenhanced noenhanced
r1 = system("awk 'NR==1{print \$2}' $out/tuning_threads.dat") + 0
plot for [i=0:${#tuning_titles[@]}-1] "$out/tuning_threads.dat" index i using 1:2 \\
       with linespoints pt 7 ps 1.5 title word("${tuning_titles[*]// /_}", i+1), \\
     r1*x with lines dt 2 title "ideal (linear, from the first)", \\
     "<echo 2 ".sprintf("%g", 1.7*r1) using 1:2 with points pt 2 ps 2 lw 2 lc rgb "red" \\
       title "target: 1.7x one thread"
GP
gnuplot "$out/tuning_threads.gp"
echo "wrote $fig/perf_identification_scaling.png $fig/perf_tuning_threads.png"
