/* csv.c — the CSV files of `vdi bench`: points.csv (one row per VDI
 * and view), configs.csv (one per VDI) and footprint.csv. */
#include "bench.h"

#include <math.h>
#include <stdio.h>

/* A finite number for the CSV files (PSNR is capped at 100 by the
 * metrics; nothing here should be NaN, but a file must never say so). */
static double fin(double v)
{
    return isfinite(v) ? v : -1.0;
}

int bench_write_csvs(const plan *p, const results *res, const char *dir)
{
    FILE *f;
    size_t i;
    if (!(f = bench_open_out(dir, "configs.csv")))
        return -1;
    fprintf(f, "dataset,kind,gamma_set,K,budget,gamma_used,supersegments,nonempty_lists,"
               "per_list,max_per_list,bytes,bytes_per_ss,encode_ms,raycast_ms,overhead,"
               "encode_reps,write_ms,gles2_load_ms,gles2_load_lib_ms,cpu_load_ms,load_reps,"
               "gpu_bytes,gpu_bytes_per_ss,encode_proc_ms,raycast_proc_ms,overhead_proc,"
               "draw_calls,index_bits,half_float_target\n");
    for (i = 0; i < res->nv; i++) {
        const vdi_row *v = &res->v[i];
        fprintf(f, "%s,%s,%g,%u,%g,%.6g,%llu,%llu,%.3f,%llu,%llu,%.3f,%.2f,%.2f,%.3f,%d,%.2f,"
                   "%.2f,%.2f,%.2f,%d,%llu,%.2f,%.2f,%.2f,%.3f,%u,%d,%d\n",
                p->sets[v->set].name, kind_names[v->cfg.kind], v->cfg.gamma, (unsigned)v->cfg.K,
                v->cfg.budget, v->gamma_used, (unsigned long long)v->ss,
                (unsigned long long)v->nonempty,
                v->nonempty ? (double)v->ss / (double)v->nonempty : 0.0,
                (unsigned long long)v->max_list, (unsigned long long)v->bytes,
                v->ss ? (double)v->bytes / (double)v->ss : 0.0, v->enc_ms, v->ray_ms,
                v->ray_ms > 0 ? v->enc_ms / v->ray_ms : 0.0, v->enc_reps, v->write_ms,
                v->load_gl_ms, v->load_gl_lib_ms, v->load_cpu_ms, v->load_reps,
                (unsigned long long)v->gpu_bytes, v->gpu_per_ss, v->enc_proc, v->ray_proc,
                v->ray_proc > 0 ? v->enc_proc / v->ray_proc : 0.0, (unsigned)v->draw_calls,
                v->index_bits, v->half_float);
    }
    fclose(f);

    if (!(f = bench_open_out(dir, "points.csv")))
        return -1;
    fprintf(f, "dataset,kind,gamma_set,K,budget,gamma_used,angle,supersegments,per_list,bytes,"
               "order_ms,gles2_draw_ms,gles2_frame_ms,gles2_reps,reordered,cpu_ms,cpu_reps,"
               "raycast_ms,speedup_gles2,speedup_cpu,gles2_rmse,gles2_psnr,gles2_ssim,"
               "cpuq_rmse,cpuq_psnr,cpuq_ssim,cpuf_rmse,cpuf_psnr,cpuf_ssim,gles2_frame_proc_ms,"
               "cpu_proc_ms,raycast_proc_ms,speedup_gles2_proc,speedup_cpu_proc\n");
    for (i = 0; i < res->nw; i++) {
        const view_row *w = &res->w[i];
        const vdi_row *v = &res->v[w->vdi];
        fprintf(f, "%s,%s,%g,%u,%g,%.6g,%g,%llu,%.3f,%llu,%.3f,%.3f,%.3f,%d,%d,%.3f,%d,%.3f,"
                   "%.4f,%.4f,%.4f,%.3f,%.5f,%.4f,%.3f,%.5f,%.4f,%.3f,%.5f,%.3f,%.3f,%.3f,%.4f,%.4f\n",
                p->sets[v->set].name, kind_names[v->cfg.kind], v->cfg.gamma, (unsigned)v->cfg.K,
                v->cfg.budget, v->gamma_used, w->angle, (unsigned long long)v->ss,
                v->nonempty ? (double)v->ss / (double)v->nonempty : 0.0,
                (unsigned long long)v->bytes, w->order_ms, w->draw_ms, w->frame_ms, w->gl_reps,
                w->reordered > 0, w->cpu_ms, w->cpu_reps, w->gt_ms,
                w->frame_ms > 0 ? w->gt_ms / w->frame_ms : 0.0,
                w->cpu_ms > 0 ? w->gt_ms / w->cpu_ms : 0.0, fin(w->gl.rmse), fin(w->gl.psnr),
                fin(w->gl.ssim), fin(w->cpu.rmse), fin(w->cpu.psnr), fin(w->cpu.ssim),
                fin(w->flt.rmse), fin(w->flt.psnr), fin(w->flt.ssim), w->frame_proc, w->cpu_proc,
                w->gt_proc, w->frame_proc > 0 ? w->gt_proc / w->frame_proc : 0.0,
                w->cpu_proc > 0 ? w->gt_proc / w->cpu_proc : 0.0);
    }
    fclose(f);

    if (!(f = bench_open_out(dir, "footprint.csv")))
        return -1;
    fprintf(f, "scene,supersegments,nonempty_lists,pixels,layout,file_bytes,head_bytes,"
               "meta_bytes,tidx_bytes,tile_packed,tile_unpacked,uncompressed_file_bytes,"
               "compression_saved,metadata_saved,tiles_total,tiles_present,tiles_absent,"
               "empty_tile_cost,empty_tiles_saved,grey_saved,contiguous_saved,"
               "dense_slot_bytes,float_form_bytes,gpu_bytes,gpu_geometry_bytes,"
               "gpu_target_bytes,gpu_geometry_per_ss,vertex_bytes,index_bits,"
               "paper_gpu_bytes,grey_saved_unpacked,contiguous_saved_unpacked\n");
    for (i = 0; i < res->nf; i++) {
        const footprint *t = &res->f[i];
        uint64_t absent = t->tiles_total - t->tiles_present;
        fprintf(f, "%s,%llu,%llu,%llu,%s%s%s,%llu,%llu,%llu,%llu,%llu,%llu,%llu,%lld,%lld,"
                   "%llu,%llu,%llu,%llu,%llu,%lld,%lld,%llu,%llu,%llu,%llu,%llu,%.2f,%u,%d,"
                   "%llu,%lld,%lld\n",
                t->scene, (unsigned long long)t->ss, (unsigned long long)t->nonempty,
                (unsigned long long)t->pixels, (t->layout & VDI_LAYOUT_GREY) ? "grey" : "rgba",
                (t->layout & VDI_LAYOUT_CONTIGUOUS) ? "+contiguous" : "", "",
                (unsigned long long)t->file_bytes, (unsigned long long)t->head_bytes,
                (unsigned long long)t->meta_bytes, (unsigned long long)t->tidx_bytes,
                (unsigned long long)t->tile_packed, (unsigned long long)t->tile_unpacked,
                (unsigned long long)t->stored_bytes,
                (long long)t->stored_bytes - (long long)t->file_bytes,
                (long long)t->file_bytes - (long long)t->no_meta_bytes,
                (unsigned long long)t->tiles_total, (unsigned long long)t->tiles_present,
                (unsigned long long)absent, (unsigned long long)t->empty_tile_cost,
                (unsigned long long)(absent * t->empty_tile_cost), (long long)t->grey_saved,
                (long long)t->contig_saved, (unsigned long long)t->dense_bytes,
                (unsigned long long)t->float_bytes, (unsigned long long)t->gpu_bytes,
                (unsigned long long)t->gpu_geom_bytes,
                (unsigned long long)(t->gpu_bytes - t->gpu_geom_bytes),
                t->ss ? (double)t->gpu_geom_bytes / (double)t->ss : 0.0, t->vertex_bytes,
                t->index_bits, (unsigned long long)(182u * t->ss),
                t->grey_saved >= 0 ? (long long)(2u * t->ss) : -1LL,
                t->contig_saved >= 0 ? (long long)(2u * (t->ss - t->nonempty)) : -1LL);
    }
    fclose(f);
    return 0;
}
