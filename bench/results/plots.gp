# plots.gp: written by vdi bench; run in this folder with gnuplot.
set encoding utf8
set grid
set key top right font ',8'
set terminal pngcairo size 1120,840 font ',9'
set output 'error_vs_time.png'
set multiplot layout 2,2 title "Error against GLES2 frame time (llvmpipe, 256x256)\npoints: the γ sweep, right (fine) to left (coarse)"
set logscale x
set xlabel 'GLES2 frame ms (order + draw + finish)'
set ylabel 'RMSE against the raycast (8-bit)'
set title 'shepp-logan'
plot 'et.dat' index 0 using 1:2 with linespoints title '0°', 'et.dat' index 1 using 1:2 with linespoints title '5°', 'et.dat' index 2 using 1:2 with linespoints title '10°', 'et.dat' index 3 using 1:2 with linespoints title '22.5°', 'et.dat' index 4 using 1:2 with linespoints title '45°', 'et.dat' index 5 using 1:2 with linespoints title '90°', 'et.dat' index 6 using 1:2 with linespoints title '135°', 'et.dat' index 7 using 1:2 with linespoints title '180°'
set title 'marschner-lobb'
plot 'et.dat' index 8 using 1:2 with linespoints title '0°', 'et.dat' index 9 using 1:2 with linespoints title '5°', 'et.dat' index 10 using 1:2 with linespoints title '10°', 'et.dat' index 11 using 1:2 with linespoints title '22.5°', 'et.dat' index 12 using 1:2 with linespoints title '45°', 'et.dat' index 13 using 1:2 with linespoints title '90°', 'et.dat' index 14 using 1:2 with linespoints title '135°', 'et.dat' index 15 using 1:2 with linespoints title '180°'
set title 'lidc2'
plot 'et.dat' index 16 using 1:2 with linespoints title '0°', 'et.dat' index 17 using 1:2 with linespoints title '5°', 'et.dat' index 18 using 1:2 with linespoints title '10°', 'et.dat' index 19 using 1:2 with linespoints title '22.5°', 'et.dat' index 20 using 1:2 with linespoints title '45°', 'et.dat' index 21 using 1:2 with linespoints title '90°', 'et.dat' index 22 using 1:2 with linespoints title '135°', 'et.dat' index 23 using 1:2 with linespoints title '180°'
set title 'headsq'
plot 'et.dat' index 24 using 1:2 with linespoints title '0°', 'et.dat' index 25 using 1:2 with linespoints title '5°', 'et.dat' index 26 using 1:2 with linespoints title '10°', 'et.dat' index 27 using 1:2 with linespoints title '22.5°', 'et.dat' index 28 using 1:2 with linespoints title '45°', 'et.dat' index 29 using 1:2 with linespoints title '90°', 'et.dat' index 30 using 1:2 with linespoints title '135°', 'et.dat' index 31 using 1:2 with linespoints title '180°'
unset multiplot
unset logscale x
set terminal pngcairo size 1120,420 font ',9'
set output 'gamma.png'
set multiplot layout 1,2 title 'Supersegments and file bytes against γ (K unlimited)'
set logscale x
set xtics ('0' 0.001, '0.01' 0.01, '0.03' 0.03, '0.1' 0.1, '0.3' 0.3, '1' 1)
set xlabel 'γ (Eq. 5)'
set ylabel 'supersegments per non-empty list'
set logscale y
set title ''
plot 'gamma.dat' index 0 using 1:2 with linespoints title 'shepp-logan', 'gamma.dat' index 1 using 1:2 with linespoints title 'marschner-lobb', 'gamma.dat' index 2 using 1:2 with linespoints title 'lidc2', 'gamma.dat' index 3 using 1:2 with linespoints title 'headsq'
set ylabel 'file bytes'
plot 'gamma.dat' index 0 using 1:3 with linespoints title 'shepp-logan', 'gamma.dat' index 1 using 1:3 with linespoints title 'marschner-lobb', 'gamma.dat' index 2 using 1:3 with linespoints title 'lidc2', 'gamma.dat' index 3 using 1:3 with linespoints title 'headsq'
unset multiplot
unset logscale
set xtics autofreq
set terminal pngcairo size 720,480 font ',9'
set output 'error_vs_angle.png'
set title "Error against orbit angle (γ 0.03, K unlimited)\nsolid: GLES2; dashed: CPU reference on the codes; dotted: CPU on floats"
set xlabel 'orbit angle from the generating view (degrees)'
set ylabel 'RMSE against the raycast (8-bit)'
set xtics 0,45,180
plot 'angle.dat' index 0 using 1:2 with linespoints lc 1 title 'shepp-logan', '' index 0 using 1:3 with lines dt 2 lc 1 notitle, '' index 0 using 1:4 with lines dt 3 lc 1 notitle, 'angle.dat' index 1 using 1:2 with linespoints lc 2 title 'marschner-lobb', '' index 1 using 1:3 with lines dt 2 lc 2 notitle, '' index 1 using 1:4 with lines dt 3 lc 2 notitle, 'angle.dat' index 2 using 1:2 with linespoints lc 3 title 'lidc2', '' index 2 using 1:3 with lines dt 2 lc 3 notitle, '' index 2 using 1:4 with lines dt 3 lc 3 notitle, 'angle.dat' index 3 using 1:2 with linespoints lc 4 title 'headsq', '' index 3 using 1:3 with lines dt 2 lc 4 notitle, '' index 3 using 1:4 with lines dt 3 lc 4 notitle
set xtics autofreq
set terminal pngcairo size 1120,840 font ',9'
set output 'k_budget.png'
set multiplot layout 2,2 title "Error against supersegments: γ sweep, cap K (merge), budget mode\n(mean RMSE over the angles of the K/budget subset)"
set logscale x
set xlabel 'supersegments'
set ylabel 'mean RMSE (8-bit)'
set title 'shepp-logan'
plot 'kb.dat' index 0 using 1:2 with linespoints title 'gamma', 'kb.dat' index 1 using 1:2 with linespoints title 'K', 'kb.dat' index 2 using 1:2 with linespoints title 'budget'
set title 'marschner-lobb'
plot 'kb.dat' index 3 using 1:2 with linespoints title 'gamma', 'kb.dat' index 4 using 1:2 with linespoints title 'K', 'kb.dat' index 5 using 1:2 with linespoints title 'budget'
set title 'lidc2'
plot 'kb.dat' index 6 using 1:2 with linespoints title 'gamma', 'kb.dat' index 7 using 1:2 with linespoints title 'K', 'kb.dat' index 8 using 1:2 with linespoints title 'budget'
set title 'headsq'
plot 'kb.dat' index 9 using 1:2 with linespoints title 'gamma', 'kb.dat' index 10 using 1:2 with linespoints title 'K', 'kb.dat' index 11 using 1:2 with linespoints title 'budget'
unset multiplot
