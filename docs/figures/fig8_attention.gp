set terminal pngcairo size 900,520 font 'sans,11'
set output 'docs/figures/fig8_attention.png'
set datafile separator ','
set key top left
set grid
set xlabel 'attention percentile (last attention layer)'
set ylabel 'spatial distance (px)'
set key top right
set title 'Fig. 8 (378 pairs, 42459 correspondences; Spearman trained 0.158, untrained 0.035)'
plot 'docs/figures/fig8.csv' every ::1 using 1:2 with linespoints lw 2 title 'trained', '' every ::1 using 1:3 with linespoints dt 2 title 'untrained (same init)', '' every ::1 using 1:4 with lines dt 3 title 'mean to all'
