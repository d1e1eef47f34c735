/* plots.c — the plots of `vdi bench`: the *.dat files, the gnuplot
 * script plots.gp and, when gnuplot is on the PATH, its PNG plots. */
#include "bench.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* gamma = 0 has no place on a log axis: it is drawn at 1e-3, labelled 0. */
static double gamma_x(double g)
{
    return g > 0 ? g : 1e-3;
}

int bench_present_sets(const plan *p, const results *res, int *ids)
{
    int s, n = 0;
    size_t i;
    for (s = 0; s < p->nsets; s++)
        for (i = 0; i < res->nv; i++)
            if (res->v[i].set == s) {
                ids[n++] = s;
                break;
            }
    return n;
}

static int write_plot_data(const plan *p, const results *res, const char *dir, const int *ids,
                           int nids)
{
    FILE *f;
    int si, a;
    size_t i;
    /* et.dat: block (set, angle): frame ms, RMSE, PSNR, gamma — the gamma
     * sweep, fine to coarse. */
    if (!(f = bench_open_out(dir, "et.dat")))
        return -1;
    for (si = 0; si < nids; si++)
        for (a = 0; a < p->nangles; a++) {
            fprintf(f, "# %s angle %g: gles2_frame_ms gles2_rmse gles2_psnr gamma\n",
                    p->sets[ids[si]].name, p->angles[a]);
            for (i = 0; i < res->nv; i++) {
                const view_row *w;
                if (res->v[i].set != ids[si] || res->v[i].cfg.kind != KIND_GAMMA)
                    continue;
                if ((w = bench_view_at(res, i, p->angles[a])))
                    fprintf(f, "%.3f %.4f %.4f %g\n", w->frame_ms, w->gl.rmse, w->gl.psnr,
                            res->v[i].cfg.gamma);
            }
            fprintf(f, "\n\n");
        }
    fclose(f);
    /* gamma.dat: block set: gamma_x, per list, bytes, supersegments. */
    if (!(f = bench_open_out(dir, "gamma.dat")))
        return -1;
    for (si = 0; si < nids; si++) {
        fprintf(f, "# %s: gamma_x per_list bytes supersegments gamma\n", p->sets[ids[si]].name);
        for (i = 0; i < res->nv; i++) {
            const vdi_row *v = &res->v[i];
            if (v->set != ids[si] || v->cfg.kind != KIND_GAMMA)
                continue;
            fprintf(f, "%g %.4f %llu %llu %g\n", gamma_x(v->cfg.gamma),
                    v->nonempty ? (double)v->ss / (double)v->nonempty : 0.0,
                    (unsigned long long)v->bytes, (unsigned long long)v->ss, v->cfg.gamma);
        }
        fprintf(f, "\n\n");
    }
    fclose(f);
    /* angle.dat: block set: angle, RMSE of gles2 / cpu codes / cpu float at
     * the reference gamma. */
    if (!(f = bench_open_out(dir, "angle.dat")))
        return -1;
    for (si = 0; si < nids; si++) {
        fprintf(f, "# %s gamma %g: angle gles2_rmse cpuq_rmse cpuf_rmse\n",
                p->sets[ids[si]].name, p->ref_gamma);
        for (i = 0; i < res->nv; i++) {
            const vdi_row *v = &res->v[i];
            if (v->set != ids[si] || v->cfg.kind != KIND_GAMMA || v->cfg.gamma != p->ref_gamma)
                continue;
            for (a = 0; a < p->nangles; a++) {
                const view_row *w = bench_view_at(res, i, p->angles[a]);
                if (w)
                    fprintf(f, "%g %.4f %.4f %.4f\n", w->angle, w->gl.rmse, w->cpu.rmse,
                            w->flt.rmse);
            }
        }
        fprintf(f, "\n\n");
    }
    fclose(f);
    /* kb.dat: block (set, kind): supersegments, mean GLES2 RMSE over the
     * subset angles (gamma sweep included for reference). */
    if (!(f = bench_open_out(dir, "kb.dat")))
        return -1;
    for (si = 0; si < nids; si++) {
        int k;
        for (k = 0; k < 3; k++) {
            fprintf(f, "# %s %s: supersegments mean_rmse mean_psnr (angles of the subset)\n",
                    p->sets[ids[si]].name, kind_names[k]);
            for (i = 0; i < res->nv; i++) {
                const vdi_row *v = &res->v[i];
                double rm = 0, ps = 0;
                int j, m = 0;
                if (v->set != ids[si] || (int)v->cfg.kind != k)
                    continue;
                for (j = 0; j < p->nsubset; j++) {
                    const view_row *w = bench_view_at(res, i, p->subset[j]);
                    if (w) {
                        rm += w->gl.rmse;
                        ps += w->gl.psnr;
                        m++;
                    }
                }
                if (m)
                    fprintf(f, "%llu %.4f %.4f\n", (unsigned long long)v->ss, rm / m, ps / m);
            }
            fprintf(f, "\n\n");
        }
    }
    fclose(f);
    return 0;
}

static void layout_of(int n, int *rows, int *cols)
{
    *cols = n > 1 ? 2 : 1;
    *rows = (n + *cols - 1) / *cols;
}

/* Writes plots.gp and runs gnuplot in DIR. Returns 1 if plots were drawn,
 * 0 if gnuplot is absent, -1 on failure. */
int bench_draw_plots(const plan *p, const results *res, const char *dir, const int *ids,
                     int nids, char *note, size_t notelen)
{
    FILE *f;
    int si, a, rows, cols, k, rc;
    char cmd[1400];
    if (write_plot_data(p, res, dir, ids, nids) != 0)
        return -1;
    if (!(f = bench_open_out(dir, "plots.gp")))
        return -1;
    layout_of(nids, &rows, &cols);
    fprintf(f, "# plots.gp: written by vdi bench; run in this folder with gnuplot.\n"
               "set encoding utf8\nset grid\nset key top right font ',8'\n");
    fprintf(f, "set terminal pngcairo size %d,%d font ',9'\n", 560 * cols, 420 * rows);
    fprintf(f, "set output 'error_vs_time.png'\n"
               "set multiplot layout %d,%d title \"Error against GLES2 frame time "
               "(llvmpipe, %ux%u)\\npoints: the γ sweep, right (fine) to left (coarse)\"\n"
               "set logscale x\nset xlabel 'GLES2 frame ms (order + draw + finish)'\n"
               "set ylabel 'RMSE against the raycast (8-bit)'\n",
            rows, cols, p->width, p->height);
    for (si = 0; si < nids; si++) {
        fprintf(f, "set title '%s'\nplot ", p->sets[ids[si]].name);
        for (a = 0; a < p->nangles; a++)
            fprintf(f, "%s'et.dat' index %d using 1:2 with linespoints title '%g°'",
                    a ? ", " : "", si * p->nangles + a, p->angles[a]);
        fprintf(f, "\n");
    }
    fprintf(f, "unset multiplot\nunset logscale x\n");
    fprintf(f, "set terminal pngcairo size 1120,420 font ',9'\n"
               "set output 'gamma.png'\nset multiplot layout 1,2 title "
               "'Supersegments and file bytes against γ (K unlimited)'\n"
               "set logscale x\nset xtics ('0' 0.001, '0.01' 0.01, '0.03' 0.03, '0.1' 0.1, "
               "'0.3' 0.3, '1' 1)\nset xlabel 'γ (Eq. 5)'\n"
               "set ylabel 'supersegments per non-empty list'\nset logscale y\nset title ''\n"
               "plot ");
    for (si = 0; si < nids; si++)
        fprintf(f, "%s'gamma.dat' index %d using 1:2 with linespoints title '%s'",
                si ? ", " : "", si, p->sets[ids[si]].name);
    fprintf(f, "\nset ylabel 'file bytes'\nplot ");
    for (si = 0; si < nids; si++)
        fprintf(f, "%s'gamma.dat' index %d using 1:3 with linespoints title '%s'",
                si ? ", " : "", si, p->sets[ids[si]].name);
    fprintf(f, "\nunset multiplot\nunset logscale\nset xtics autofreq\n");
    fprintf(f, "set terminal pngcairo size 720,480 font ',9'\n"
               "set output 'error_vs_angle.png'\n"
               "set title \"Error against orbit angle (γ %g, K unlimited)\\n"
               "solid: GLES2; dashed: CPU reference on the codes; dotted: CPU on floats\"\n"
               "set xlabel 'orbit angle from the generating view (degrees)'\n"
               "set ylabel 'RMSE against the raycast (8-bit)'\nset xtics 0,45,180\nplot ",
            p->ref_gamma);
    for (si = 0; si < nids; si++)
        fprintf(f, "%s'angle.dat' index %d using 1:2 with linespoints lc %d title '%s', "
                   "'' index %d using 1:3 with lines dt 2 lc %d notitle, "
                   "'' index %d using 1:4 with lines dt 3 lc %d notitle",
                si ? ", " : "", si, si + 1, p->sets[ids[si]].name, si, si + 1, si, si + 1);
    fprintf(f, "\nset xtics autofreq\n");
    fprintf(f, "set terminal pngcairo size %d,%d font ',9'\n"
               "set output 'k_budget.png'\n"
               "set multiplot layout %d,%d title \"Error against supersegments: γ sweep, cap K "
               "(merge), budget mode\\n(mean RMSE over the angles of the K/budget subset)\"\n"
               "set logscale x\nset xlabel 'supersegments'\n"
               "set ylabel 'mean RMSE (8-bit)'\n",
            560 * cols, 420 * rows, rows, cols);
    for (si = 0; si < nids; si++) {
        fprintf(f, "set title '%s'\nplot ", p->sets[ids[si]].name);
        for (k = 0; k < 3; k++)
            fprintf(f, "%s'kb.dat' index %d using 1:2 with linespoints title '%s'",
                    k ? ", " : "", si * 3 + k, kind_names[k]);
        fprintf(f, "\n");
    }
    fprintf(f, "unset multiplot\n");
    fclose(f);
    if (system("command -v gnuplot >/dev/null 2>&1") != 0) {
        snprintf(note, notelen, "gnuplot is not on the PATH: no plots were drawn "
                                "(plots.gp and the .dat files are written; run gnuplot "
                                "plots.gp in %s)", dir);
        return 0;
    }
    snprintf(cmd, sizeof cmd, "cd '%s' && gnuplot plots.gp", dir);
    rc = system(cmd);
    if (rc != 0) {
        snprintf(note, notelen, "gnuplot failed (status %d) on %s/plots.gp", rc, dir);
        return -1;
    }
    return 1;
}
