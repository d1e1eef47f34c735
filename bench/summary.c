/* summary.c — summary.md of `vdi bench`: the run, the design of the
 * sweep, the tables and what the plots show. */
#include "bench.h"

#include <stdio.h>
#include <string.h>

static void psnr_cell(FILE *f, const results *res, size_t vi, double angle)
{
    const view_row *w = bench_view_at(res, vi, angle);
    if (w)
        fprintf(f, " %.2f |", w->gl.psnr);
    else
        fprintf(f, " – |");
}

/* The config of set s and kind k with the best mean GLES2 PSNR, and the
 * one with the fewest supersegments within 1 dB of it (a count, not a
 * time: deterministic, and what the GLES2 frame and the file grow with). */
static void best_of(const results *res, int s, cfg_kind k, long *best, long *knee)
{
    size_t i;
    double bp = -1e9;
    uint64_t kt = UINT64_MAX;
    agg g;
    *best = *knee = -1;
    for (i = 0; i < res->nv; i++) {
        if (res->v[i].set != s || res->v[i].cfg.kind != k)
            continue;
        bench_aggregate(res, i, &g);
        if (g.n && g.psnr_gl > bp) {
            bp = g.psnr_gl;
            *best = (long)i;
        }
    }
    for (i = 0; i < res->nv && *best >= 0; i++) {
        if (res->v[i].set != s || res->v[i].cfg.kind != k)
            continue;
        bench_aggregate(res, i, &g);
        if (g.n && g.psnr_gl >= bp - 1.0 && res->v[i].ss < kt) {
            kt = res->v[i].ss;
            *knee = (long)i;
        }
    }
}

static void describe(FILE *f, const results *res, long vi)
{
    agg g;
    char l[64];
    const vdi_row *v = &res->v[vi];
    bench_aggregate(res, (size_t)vi, &g);
    bench_cfg_label(&v->cfg, l, sizeof l);
    fprintf(f, "%s (%.1f supersegments per list, %llu bytes, mean PSNR %.2f dB, "
               "median frame %.1f ms, raycast/frame %.2f)",
            l, v->nonempty ? (double)v->ss / (double)v->nonempty : 0.0,
            (unsigned long long)v->bytes, g.psnr_gl, g.frame_ms, g.speed_gl);
}

int bench_write_summary(const plan *p, const results *res, const char *dir, const run_info *ri,
                        const int *ids, int nids)
{
    FILE *f = bench_open_out(dir, "summary.md");
    size_t i;
    int si, a;
    if (!f)
        return -1;
    fprintf(f, "# vdi bench: error against run time%s\n\n", p->quick ? " (--quick)" : "");
    fprintf(f, "Written by `%s` on %s (%.0f s).\n\n", ri->command, ri->date, ri->wall_s);
    fprintf(f, "## Machine\n\n"
               "| | |\n| --- | --- |\n| CPU | %s |\n| cores online | %ld |\n"
               "| GL_RENDERER | %s |\n| GL_VERSION | %s |\n"
               "| load average at start | %s |\n| load average at end | %s |\n\n",
            ri->cpu, ri->cores, ri->gl->renderer, ri->gl->version, ri->load0, ri->load1);
    fprintf(f, "The load averages are there because this machine is shared: the timings "
               "are medians, but other work on the same cores slows every column alike "
               "only on average.\n\n");
    fprintf(f, "## Design\n\n"
               "- Image %ux%u, the CLI's default orbit camera (azimuth 30°, elevation 20°, "
               "distance 2.5 r, fov 40°, up z), step 0.5 voxel, early ray termination at "
               "0.999, all cores.\n"
               "- **gamma sweep** (K unlimited) over every orbit angle:",
            p->width, p->height);
    for (i = 0; i < (size_t)p->ncfgs; i++)
        if (p->cfgs[i].kind == KIND_GAMMA)
            fprintf(f, " %g", p->cfgs[i].gamma);
    fprintf(f, "; angles");
    for (a = 0; a < p->nangles; a++)
        fprintf(f, " %g°", p->angles[a]);
    fprintf(f, ".\n- **cap K** (merge of the most similar neighbours, the encoder's default) "
               "and **budget mode** (one global gamma for a target mean per non-empty list, "
               "the default) over the angles");
    for (a = 0; a < p->nsubset; a++)
        fprintf(f, " %g°", p->subset[a]);
    fprintf(f, ":");
    for (i = 0; i < (size_t)p->ncfgs; i++) {
        char l[64];
        if (p->cfgs[i].kind == KIND_GAMMA)
            continue;
        bench_cfg_label(&p->cfgs[i], l, sizeof l);
        fprintf(f, " %s;", l);
    }
    fprintf(f, " (not the full cross product: it would not fit in the time this report "
               "may take on 2 shared cores).\n"
               "- **quantized against float**: every VDI of the sweep is drawn by the CPU "
               "reference twice, from the file's 8/16-bit codes and from the encoder's float "
               "form (the GLES2 runtime only ever sees the codes). GLES2 − CPU(codes) is "
               "the runtime's own error, CPU(codes) − CPU(float) what quantization costs, "
               "CPU(float) what the VDI approximation costs.\n"
               "- **Ground truth**: the encoder's raycaster with every optimisation on "
               "(all cores, empty-space skipping, early ray termination, no VDI output) at "
               "the orbit camera of each angle, as `vdi raycast --orbit`. Its time is the "
               "*raycast ms* column and the overhead baseline.\n"
               "- **Times** are medians of %d runs (5 when a run takes under 300 ms, %d "
               "under 50 ms; a step that took over %.1f s once is run once; points.csv and "
               "configs.csv give the counts). *encode* is one "
               "raycast pass making the image and the VDI (`vdi encode`'s ms), *overhead* "
               "encode / plain raycast at the generating view. *load* is file bytes to a "
               "drawable renderer (GLES2: vdi_gles2_create_from_memory, decode + geometry "
               "+ upload; CPU: read + create). A GLES2 *frame* is set_view from another "
               "view (the eye at the box centre, whose list order differs from every orbit "
               "view's, so each timed frame pays for rebuilding its O(L) list order, "
               "*order ms*: the worst case of a moving camera) + "
               "clear + draw + glFinish, into an RGBA8 FBO on EGL surfaceless. The first "
               "draw of each renderer is a warm-up and not timed. *CPU ms* is the "
               "reference renderer (double precision, all cores) on the codes.\n"
               "- **Errors**: RMSE (8-bit), PSNR and SSIM as `vdi diff` computes them, of "
               "each image over black against the raycast of the same view.\n\n",
            BENCH_REPS, BENCH_MAX_REPS, BENCH_SLOW_MS / 1000.0);
    if (p->quick)
        fprintf(f, "`--quick` is the check `make test` runs in both of its passes (once "
                   "under ASan+UBSan, several times slower), so it is kept small: one 64³ "
                   "phantom at 128², two γ over three angles and one K and one budget over "
                   "two. Its numbers show that the pipeline works, not what it costs: run "
                   "`make bench` for those.\n\n");
    for (i = 0; i < (size_t)res->nskipped; i++)
        fprintf(f, "Skipped: %s\n\n", res->skipped[i]);

    fprintf(f, "## Results\n\nTimes are medians and *mean PSNR* / *mean SSIM* means over the "
               "angles every config has,");
    for (a = 0; a < p->nsubset; a++)
        fprintf(f, " %g°", p->subset[a]);
    fprintf(f, " (so that the γ sweep, K and budget compare alike; every angle of the γ "
               "sweep is in points.csv and the plots). PSNR: GLES2 against the raycast "
               "(dB); speed-up: raycast ms / "
               "GLES2 frame ms. *overhead* and *speed-up* are given twice: wall clock / "
               "process CPU time (all threads; the work done, which the other load on a "
               "shared machine disturbs far less).\n\n"
               "| dataset | config | γ used | supersegments | per list | bytes | overhead | "
               "GLES2 load ms | order ms | GLES2 frame ms | CPU ms | raycast ms | speed-up | "
               "PSNR 0° | PSNR 10° | PSNR 45° | PSNR 90° | mean PSNR | mean SSIM |\n"
               "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | "
               "---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    for (i = 0; i < res->nv; i++) {
        const vdi_row *v = &res->v[i];
        agg g;
        char l[64];
        bench_aggregate(res, i, &g);
        bench_cfg_label(&v->cfg, l, sizeof l);
        fprintf(f, "| %s | %s | %.4g | %llu | %.2f | %llu | %.2f / %.2f | %.0f | %.1f | %.1f | "
                   "%.1f | %.1f | %.2f / %.2f |",
                p->sets[v->set].name, l, v->gamma_used, (unsigned long long)v->ss,
                v->nonempty ? (double)v->ss / (double)v->nonempty : 0.0,
                (unsigned long long)v->bytes, v->ray_ms > 0 ? v->enc_ms / v->ray_ms : 0.0,
                v->ray_proc > 0 ? v->enc_proc / v->ray_proc : 0.0, v->load_gl_ms, g.order_ms,
                g.frame_ms, g.cpu_ms, g.gt_ms, g.speed_gl, g.speed_gl_proc);
        psnr_cell(f, res, i, 0);
        psnr_cell(f, res, i, 10);
        psnr_cell(f, res, i, 45);
        psnr_cell(f, res, i, 90);
        fprintf(f, " %.2f | %.4f |\n", g.psnr_gl, g.ssim_gl);
    }
    fprintf(f, "\n### Where the error comes from (γ sweep, mean RMSE over the same angles)\n\n"
               "| dataset | γ | CPU on floats | CPU on codes | GLES2 |\n"
               "| --- | ---: | ---: | ---: | ---: |\n");
    for (i = 0; i < res->nv; i++) {
        agg g;
        if (res->v[i].cfg.kind != KIND_GAMMA)
            continue;
        bench_aggregate(res, i, &g);
        fprintf(f, "| %s | %g | %.3f | %.3f | %.3f |\n", p->sets[res->v[i].set].name,
                res->v[i].cfg.gamma, g.rmse_flt, g.rmse_cpu, g.rmse_gl);
    }
    fprintf(f, "\n### Best γ and K per dataset\n\n"
               "*best*: the highest mean GLES2 PSNR of its kind; *fewest supersegments "
               "within 1 dB*: the smallest VDI whose mean PSNR is within 1 dB of that (a "
               "count rather than a time, since counts are exact and the frame time and "
               "the file grow with them). Means over the angles above.\n\n");
    for (si = 0; si < nids; si++) {
        int k;
        fprintf(f, "- **%s**\n", p->sets[ids[si]].name);
        for (k = 0; k < 3; k++) {
            long best, knee;
            best_of(res, ids[si], (cfg_kind)k, &best, &knee);
            if (best < 0)
                continue;
            fprintf(f, "  - %s sweep: best ", kind_names[k]);
            describe(f, res, best);
            fprintf(f, "; fewest supersegments within 1 dB ");
            describe(f, res, knee);
            fprintf(f, "\n");
        }
    }
    fprintf(f, "\n## Footprint\n\nPer scene (the reference γ %g, K unlimited; the last row, "
               "when present, is the first dataset with a grey transfer function, the scene "
               "the grey layout is for), bytes. *saved* = what the file would cost without "
               "that saving minus what it costs (compressed, as the file stores it; the "
               "layouts' savings before compression are given too: spec §9.2, 2 bytes "
               "per supersegment for grey, 2 per supersegment past the first of a list "
               "for contiguous), measured by writing the same codes with "
               "the format library: uncompressed (zlib level store), with the metadata "
               "chunk, with one code changed so that the grey or contiguous layout no "
               "longer holds (n/a: the scene needs RGBA, or its lists have gaps), and each "
               "absent empty tile at the measured cost of a present one. *dense slots*: a "
               "fixed max-list-length slots of 8 B per pixel (the paper's layout, no "
               "compression). GPU: what the GLES2 runtime holds after its first draw, on "
               "its default path (the walk where fragments have highp): vertex + index "
               "buffers of the tile boxes and the list and supersegment textures "
               "(*geometry*, built on the device from the codes; the file carries no "
               "vertices) and the half-float accumulation target when it uses one (8 B "
               "per pixel); the paper's prototype needed about 182 B per supersegment. "
               "Empty tiles make no boxes at all; an empty list costs its 4 bytes of the "
               "list texture.\n\n"
               "| scene | supersegments | layout | file | uncompressed (saved) | metadata "
               "(saved) | empty tiles absent × cost (saved) | grey saved | contiguous saved | "
               "dense slots | float form | GPU total | GPU geometry (B/ss) | target | paper "
               "182 B/ss |\n"
               "| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | "
               "---: | ---: | ---: | ---: |\n",
            p->ref_gamma);
    for (i = 0; i < res->nf; i++) {
        const footprint *t = &res->f[i];
        uint64_t absent = t->tiles_total - t->tiles_present;
        fprintf(f, "| %s | %llu | %s%s | %llu | %llu (%lld) | %llu (%lld) | %llu × %llu (%llu) "
                   "|",
                t->scene, (unsigned long long)t->ss,
                (t->layout & VDI_LAYOUT_GREY) ? "grey" : "rgba",
                (t->layout & VDI_LAYOUT_CONTIGUOUS) ? "+contiguous" : "",
                (unsigned long long)t->file_bytes, (unsigned long long)t->stored_bytes,
                (long long)t->stored_bytes - (long long)t->file_bytes,
                (unsigned long long)t->meta_bytes,
                (long long)t->file_bytes - (long long)t->no_meta_bytes,
                (unsigned long long)absent, (unsigned long long)t->empty_tile_cost,
                (unsigned long long)(absent * t->empty_tile_cost));
        if (t->grey_saved >= 0)
            fprintf(f, " %lld (%llu unpacked) |", (long long)t->grey_saved,
                    (unsigned long long)(2u * t->ss));
        else
            fprintf(f, " n/a |");
        if (t->contig_saved >= 0)
            fprintf(f, " %lld (%llu unpacked) |", (long long)t->contig_saved,
                    (unsigned long long)(2u * (t->ss - t->nonempty)));
        else
            fprintf(f, " n/a |");
        fprintf(f, " %llu | %llu | %llu | %llu (%.1f) | %llu | %llu |\n",
                (unsigned long long)t->dense_bytes, (unsigned long long)t->float_bytes,
                (unsigned long long)t->gpu_bytes, (unsigned long long)t->gpu_geom_bytes,
                t->ss ? (double)t->gpu_geom_bytes / (double)t->ss : 0.0,
                (unsigned long long)(t->gpu_bytes - t->gpu_geom_bytes),
                (unsigned long long)(182u * t->ss));
    }
    fprintf(f, "\n## Plots\n\n");
    if (ri->plots > 0)
        fprintf(f, "![error against GLES2 frame time](error_vs_time.png)\n\n"
                   "![supersegments and bytes against gamma](gamma.png)\n\n"
                   "![error against angle](error_vs_angle.png)\n\n"
                   "![K and budget](k_budget.png)\n\n");
    else
        fprintf(f, "%s\n\n", ri->plot_note);
    fprintf(f, "## Files\n\n"
               "- `points.csv`: one row per VDI and view (times, errors of GLES2, of the "
               "CPU reference on the codes and on floats).\n"
               "- `configs.csv`: one row per VDI (supersegments, bytes, encode and load "
               "times, GPU bytes).\n"
               "- `footprint.csv`: the table above, with every byte count.\n"
               "- `plots.gp` and `*.dat`: the plots' script and data.\n");
    fclose(f);
    return 0;
}
