/* metrics.c — the metrics of `vdi bench` over a VDI's views: the
 * config's label, the aggregates (medians of times, means of errors) and
 * the view at one angle. Each view's own errors against the ground truth
 * are vdi_metrics_compute's (sweep.c). */
#include "bench.h"

#include <string.h>

void bench_cfg_label(const config *c, char *buf, size_t n)
{
    switch (c->kind) {
    case KIND_CAP:
        snprintf(buf, n, "K=%u, gamma %g", (unsigned)c->K, c->gamma);
        break;
    case KIND_BUDGET:
        snprintf(buf, n, "budget %g", c->budget);
        break;
    default:
        snprintf(buf, n, "gamma %g", c->gamma);
        break;
    }
}

/* The view rows of one VDI: [first, first + count). */
static size_t views_of(const results *res, size_t vi, size_t *first)
{
    size_t i, n = 0;
    *first = 0;
    for (i = 0; i < res->nw; i++)
        if (res->w[i].vdi == (int)vi) {
            if (n == 0)
                *first = i;
            n++;
        }
    return n;
}


/* Over the views of one VDI at the angles every config has (the subset:
 * so that the gamma sweep, K and budget compare alike): medians of the
 * times, means of the errors. */
void bench_aggregate(const results *res, size_t vi, agg *g)
{
    double fr[BENCH_MAX_ANGLES], or_[BENCH_MAX_ANGLES], cp[BENCH_MAX_ANGLES];
    double gt[BENCH_MAX_ANGLES], sg[BENCH_MAX_ANGLES], sc[BENCH_MAX_ANGLES];
    double sp[BENCH_MAX_ANGLES];
    size_t first, m = views_of(res, vi, &first), i;
    int n = 0, j;
    memset(g, 0, sizeof *g);
    for (i = 0; i < m && n < BENCH_MAX_ANGLES; i++) {
        const view_row *w = &res->w[first + i];
        int in = 0;
        for (j = 0; j < res->nsubset; j++)
            in |= w->angle == res->subset[j];
        if (!in)
            continue;
        fr[n] = w->frame_ms;
        or_[n] = w->order_ms;
        cp[n] = w->cpu_ms;
        gt[n] = w->gt_ms;
        sg[n] = w->frame_ms > 0 ? w->gt_ms / w->frame_ms : 0;
        sc[n] = w->cpu_ms > 0 ? w->gt_ms / w->cpu_ms : 0;
        sp[n] = w->frame_proc > 0 ? w->gt_proc / w->frame_proc : 0;
        g->psnr_gl += w->gl.psnr;
        g->ssim_gl += w->gl.ssim;
        g->rmse_gl += w->gl.rmse;
        g->psnr_cpu += w->cpu.psnr;
        g->rmse_cpu += w->cpu.rmse;
        g->psnr_flt += w->flt.psnr;
        g->rmse_flt += w->flt.rmse;
        n++;
    }
    g->n = n;
    if (n == 0)
        return;
    g->psnr_gl /= n;
    g->ssim_gl /= n;
    g->rmse_gl /= n;
    g->psnr_cpu /= n;
    g->rmse_cpu /= n;
    g->psnr_flt /= n;
    g->rmse_flt /= n;
    g->frame_ms = cli_median(fr, n);
    g->order_ms = cli_median(or_, n);
    g->cpu_ms = cli_median(cp, n);
    g->gt_ms = cli_median(gt, n);
    g->speed_gl = cli_median(sg, n);
    g->speed_cpu = cli_median(sc, n);
    g->speed_gl_proc = cli_median(sp, n);
}

const view_row *bench_view_at(const results *res, size_t vi, double angle)
{
    size_t i;
    for (i = 0; i < res->nw; i++)
        if (res->w[i].vdi == (int)vi && res->w[i].angle == angle)
            return &res->w[i];
    return NULL;
}
