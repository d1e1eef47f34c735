/* footprint.c — the footprint of `vdi bench`: a VDI's bytes in the
 * file (per chunk, and each saving measured by writing the same codes
 * without it) and on the GPU. */
#include "bench.h"

#include <string.h>

static uint64_t size_of(const vdi_image *img, const vdi_write_options *wo)
{
    vdi_error e;
    size_t n = 0;
    return vdi_write_size(img, wo, &n, &e) == VDI_OK ? (uint64_t)n : 0;
}

/* What one present tile costs in a file, measured with the format library:
 * an image of two tiles with one supersegment each against the same image
 * with one of them empty (so absent). The codes of a lone supersegment add
 * a few bytes, so this is a slight over-estimate of an empty tile's cost. */
uint64_t bench_tile_cost(const plan *p)
{
    static const double bmin[3] = { -1, -1, -1 }, bmax[3] = { 1, 1, 1 };
    vdi_orbit o;
    vdi_header h;
    vdi_image *a = NULL, *b = NULL;
    vdi_write_options wo;
    uint64_t sa, sb, p1, cost = 0;
    uint32_t tw = VDI_DEFAULT_TILE;
    (void)p;
    vdi_orbit_defaults(&o);
    memset(&h, 0, sizeof h);
    if (vdi_camera_orbit(&o, bmin, bmax, 2 * tw, tw, &h) != VDI_OK)
        return 0;
    h.width = 2 * tw;
    h.height = tw;
    memset(&wo, 0, sizeof wo);
    wo.no_meta = 1;
    p1 = tw; /* pixel (tw, 0): the first of tile 1 */
    if (vdi_image_create(&h, NULL, &a) == VDI_OK && vdi_image_create(&h, NULL, &b) == VDI_OK &&
        vdi_image_alloc(a, 1, 1, 0) == VDI_OK && vdi_image_alloc(b, 2, 1, 0) == VDI_OK) {
        uint64_t i, n = (uint64_t)h.width * h.height;
        vdi_segment sg;
        double d0 = h.depth_near + 0.4 * (h.depth_far - h.depth_near);
        sg.front = (float)d0;
        sg.back = (float)(d0 + 0.1 * (h.depth_far - h.depth_near));
        sg.r = 0.5f;
        sg.g = 0.25f;
        sg.b = 0.75f;
        sg.a = 0.5f;
        for (i = 0; i <= n; i++) {
            a->offsets[i] = i >= 1 ? 1 : 0;
            b->offsets[i] = (i >= 1 ? 1 : 0) + (i > p1 ? 1 : 0);
        }
        a->seg[0] = sg;
        b->seg[0] = sg;
        b->seg[1] = sg;
        sa = size_of(a, &wo);
        sb = size_of(b, &wo);
        if (sa && sb > sa)
            cost = sb - sa;
    }
    vdi_image_destroy(a);
    vdi_image_destroy(b);
    return cost;
}

/* The file's savings, each measured by writing the same codes without it
 * (spec §5.4 layouts, §8 compression, metadata) and the runtime's bytes. */
int bench_measure_footprint(const char *scene_name, const unsigned char *bytes, size_t size,
                            const vdi_gles2_stats *st, uint64_t per_tile, footprint *f)
{
    vdi_reader *rd = NULL;
    vdi_image *img = NULL, *alt = NULL;
    vdi_error e;
    vdi_write_options wo;
    const vdi_header *h;
    size_t i;
    uint64_t tx, ty, s0, p;
    memset(f, 0, sizeof *f);
    snprintf(f->scene, sizeof f->scene, "%s", scene_name);
    if (vdi_reader_open(bytes, size, NULL, &rd, &e) != VDI_OK)
        return cli_error(-1, CMD, "%s: reader: %s", scene_name, e.message);
    h = vdi_reader_header(rd);
    f->layout = h->layout;
    f->pixels = (uint64_t)h->width * h->height;
    tx = (h->width + h->tile_width - 1) / h->tile_width;
    ty = (h->height + h->tile_height - 1) / h->tile_height;
    f->tiles_total = tx * ty;
    f->tiles_present = vdi_reader_tile_count(rd);
    f->ss = vdi_reader_supersegments(rd);
    f->max_list = vdi_reader_max_per_list(rd);
    f->file_bytes = size;
    for (i = 0; i < vdi_reader_chunk_count(rd); i++) {
        const vdi_chunk_info *c = vdi_reader_chunk(rd, i);
        if (strcmp(c->type, "TILE") == 0) {
            f->tile_packed += c->packed;
            f->tile_unpacked += c->unpacked;
        } else if (strcmp(c->type, "HEAD") == 0) {
            f->head_bytes += c->packed;
        } else if (strcmp(c->type, "meta") == 0) {
            f->meta_bytes += c->packed;
        } else if (strcmp(c->type, "TIDX") == 0) {
            f->tidx_bytes += c->packed;
        }
    }
    vdi_reader_close(rd);
    if (vdi_read_memory(bytes, size, NULL, &img, &e) != VDI_OK)
        return cli_error(-1, CMD, "%s: read: %s", scene_name, e.message);
    for (p = 0; p < f->pixels; p++)
        if (img->offsets[p + 1] > img->offsets[p])
            f->nonempty++;
    memset(&wo, 0, sizeof wo);
    s0 = size_of(img, &wo);
    wo.level = VDI_LEVEL_STORE;
    f->stored_bytes = size_of(img, &wo);
    wo.level = 0;
    wo.no_meta = 1;
    f->no_meta_bytes = size_of(img, &wo);
    wo.no_meta = 0;
    f->grey_saved = -1;
    f->contig_saved = -1;
    /* Each layout's saving: the same codes with one supersegment changed so
     * that the layout no longer holds (one code off by one). */
    if (img->count > 0 && (f->layout & VDI_LAYOUT_GREY) && vdi_image_clone(img, &alt) == VDI_OK) {
        alt->qseg[0].r = (uint8_t)(alt->qseg[0].r ^ 1u);
        f->grey_saved = (int64_t)size_of(alt, &wo) - (int64_t)s0;
        vdi_image_destroy(alt);
        alt = NULL;
    }
    if (img->count > 0 && (f->layout & VDI_LAYOUT_CONTIGUOUS) &&
        vdi_image_clone(img, &alt) == VDI_OK) {
        uint64_t k;
        for (k = 0; k < alt->count; k++)
            if (alt->qseg[k].back > alt->qseg[k].front) {
                alt->qseg[k].back--;
                break;
            }
        f->contig_saved = (int64_t)size_of(alt, &wo) - (int64_t)s0;
        vdi_image_destroy(alt);
    }
    vdi_image_destroy(img);
    f->empty_tile_cost = per_tile;
    f->dense_bytes = f->pixels * f->max_list * 8u;
    f->float_bytes = f->ss * sizeof(vdi_segment) + (f->pixels + 1) * 8u;
    f->gpu_bytes = st->gpu_bytes;
    f->gpu_geom_bytes = (uint64_t)(st->gpu_bytes_per_supersegment * (double)st->supersegments + 0.5);
    f->vertex_bytes = st->vertex_bytes;
    f->index_bits = st->index_bits;
    f->half_float = st->half_float_target;
    return 0;
}
