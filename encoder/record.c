/* record.c — the rays of one band kept for the global budget's bisection
 * (raycast.c, choose_gamma). Each bisection step re-segments the same 1/16
 * subset of rays at another gamma; the rays' samples do not depend on gamma
 * (the march, its empty-space skipping and its early termination see only
 * the transfer function), so they are raycast once, their non-empty samples
 * recorded here as the segmenter is fed them, and every later step replays
 * the recording through the segmenter instead of raycasting again. A replay
 * feeds the segmenter exactly what the ray fed it, so each list, and the
 * gamma chosen, are those of a raycast pass to the bit.
 *
 * The recording holds one vdi__hit (24 bytes: the step index, its colour
 * and opacity) per non-empty step of the subset: per ray of the whole
 * image, 1/16 of its steps, about the size of the VDI that a budget of a
 * few supersegments per list gives; it is freed when gamma is chosen. */
#include "internal.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

void vdi__recording_free(vdi__recording *r)
{
    if (!r)
        return;
    free(r->hits);
    free(r->rays);
    memset(r, 0, sizeof *r);
}

int vdi__record_ray(vdi__recording *r, const vdi__hit *hits, size_t n, double dnear,
                    double sc, double step)
{
    vdi__rec_ray *ray;
    if (r->nh + n < n)
        return 0;
    if (r->nh + n > r->hcap) {
        size_t ncap = r->hcap ? r->hcap : 1024;
        vdi__hit *nh;
        while (ncap < r->nh + n) {
            if (ncap > SIZE_MAX / 2 / sizeof *nh)
                return 0;
            ncap *= 2;
        }
        nh = (vdi__hit *)realloc(r->hits, ncap * sizeof *nh);
        if (!nh)
            return 0;
        r->hits = nh;
        r->hcap = ncap;
    }
    if (r->nr == r->rcap) {
        size_t ncap = r->rcap ? 2 * r->rcap : 256;
        vdi__rec_ray *nr;
        if (ncap > SIZE_MAX / sizeof *nr)
            return 0;
        nr = (vdi__rec_ray *)realloc(r->rays, ncap * sizeof *nr);
        if (!nr)
            return 0;
        r->rays = nr;
        r->rcap = ncap;
    }
    memcpy(r->hits + r->nh, hits, n * sizeof *hits);
    ray = &r->rays[r->nr++];
    ray->first = r->nh;
    ray->n = n;
    ray->dnear = dnear;
    ray->sc = sc;
    ray->step = step;
    r->nh += n;
    return 1;
}

vdi_enc_result vdi__recording_replay(const vdi__recording *r, vdi_segmenter *s,
                                     uint64_t *segs, uint64_t *nonempty)
{
    size_t i;
    for (i = 0; i < r->nr; i++) {
        const vdi__rec_ray *ray = &r->rays[i];
        uint32_t n;
        vdi_enc_result st;
        vdi_segmenter_begin(s);
        vdi__segmenter_feed_hits(s, r->hits + ray->first, ray->n, ray->dnear, ray->sc,
                                 ray->step);
        st = vdi__segmenter_finish(s, &n);
        if (st != VDI_ENC_OK)
            return st;
        *segs += n;
        *nonempty += n > 0;
    }
    return VDI_ENC_OK;
}
