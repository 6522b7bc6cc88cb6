# gnuplot docs/figures/muzero_stalls/stalls.gp (run from the repository root)
# after extract.py: the default configuration on CartPole-v1, seeds that
# stall (9, 11, 16, 19; red) against seeds that solve early (2, 3; blue),
# per 100 training steps against env steps.
set terminal pngcairo size 1500,900 font ",10"
set output "docs/figures/muzero_stalls/stalls.png"
set datafile separator ","
set key top left font ",8"
set multiplot layout 2,4
d = "docs/figures/muzero_stalls/"
set xlabel "env steps"
color(s) = (s == 2 ? "#1f4fbf" : s == 3 ? "#4f8fef" : s == 9 ? "#bf1f1f" : s == 11 ? "#ef6f1f" : s == 16 ? "#9f3f9f" : "#bf9f1f")
set title "greedy evaluation mean (20 episodes)"
plot for [s in "2 3 9 11 16 19"] d."seed".s."_eval.csv" using 1:2 skip 1 with linespoints pt 7 ps 0.5 lc rgb color(s+0) title "seed ".s
set title "|v_0 - z_0| (value head vs n-step target)"
plot for [s in "2 3 9 11 16 19"] d."seed".s."_diag.csv" using 2:10 skip 1 with lines lc rgb color(s+0) title "seed ".s
set title "|stored root value - z_0|"
plot for [s in "2 3 9 11 16 19"] d."seed".s."_diag.csv" using 2:12 skip 1 with lines lc rgb color(s+0) title "seed ".s
set title "mean n-step target z_0 of the batch"
plot for [s in "2 3 9 11 16 19"] d."seed".s."_diag.csv" using 2:13 skip 1 with lines lc rgb color(s+0) title "seed ".s
set title "visit entropy of the newest episode (nats)"
plot for [s in "2 3 9 11 16 19"] d."seed".s."_diag.csv" using 2:22 skip 1 with lines lc rgb color(s+0) title "seed ".s
set title "policy loss"
plot for [s in "2 3 9 11 16 19"] d."seed".s."_diag.csv" using 2:6 skip 1 with lines lc rgb color(s+0) title "seed ".s
set title "sampling mass on the top 10% of priorities"
plot for [s in "2 3 9 11 16 19"] d."seed".s."_diag.csv" using 2:21 skip 1 with lines lc rgb color(s+0) title "seed ".s
set title "gradient norm (before the clip at 10)"
plot for [s in "2 3 9 11 16 19"] d."seed".s."_diag.csv" using 2:9 skip 1 with lines lc rgb color(s+0) title "seed ".s
unset multiplot
