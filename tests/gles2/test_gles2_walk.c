/* test_gles2_walk.c — a CPU model of the walk path (shaders/walk.vert and
 * walk.frag) in float, operation for operation, on the data the runtime
 * uploads (the depth index of slabs.h, the supersegment texels with their
 * sentinels, the uniforms of runtime.c), against the CPU reference
 * renderer in double (runtime-cpu, the truth of the golden images).
 *
 * Whole rays: every pixel centre of the synthetic VDIs of scenes.h
 * (perspective RGBA and orthographic grey generation: gaps, contiguous
 * neighbours, thin and opaque supersegments) at the 22 golden poses and at
 * 100 random new cameras per VDI (perspective at 1.5 to 4 radii, inside
 * the volume at 0.3 to 0.8 radii, behind the generating eye, orthographic),
 * at tile sides 16, 8, 5 and 1.
 *
 * Ties: some pixel rays of the golden poses lie exactly on frustum faces,
 * edges and corners, which float and double settle differently; a pixel is
 * held to the nearest of the reference for its ray and for the ray moved
 * by 1e-5 pixel along +-x and +-y (references.h).
 *
 * Bound: |model - reference| <= 4e-4 per premultiplied channel: the walk
 * stops at opacity 0.99975586 (2.4e-4 of light left, VDI_OPAQUE) and float
 * math adds a few 1e-6; measured values are printed. */
#include "scenes.h"

#include "check.h"
#include "references.h"
#include "slabs.h"

#define BOUND 4e-4
#define OPAQUE_AT 0.99975586f
#define CELL_TOL 1.0e-5f
#define BIG 1.0e30f
#define EPS 1.0e-30f
#define RANDOM_POSES 100

/* What the runtime uploads for a tile side: the texels and uniforms. */
typedef struct gpu {
    uint32_t W, H, T;
    uint16_t *dep;          /* per texel: front, back (sentinel: 65535, 0) */
    float *col;             /* per texel: r, g, b, a / 255 */
    uint32_t *ent;          /* per slab entry: its texel */
    float *flb;             /* per slab entry: the A byte (255: none) */
    vdi__slabs sl;
    uint32_t maxlist;
    float grid[4], zrange[2], bbox[4];
    float geye[16];         /* Q -> generating eye */
    double qworld[16];      /* Q -> world */
    int gen_ortho;
} gpu;

static void gpu_free(gpu *G)
{
    free(G->dep);
    free(G->col);
    free(G->ent);
    free(G->flb);
    vdi__slabs_free(&G->sl);
}

/* runtime.c's maps: A (Q -> generating clip), Q -> eye, Q -> world. */
static void q_maps(const vdi_header *h, int ortho, double qeye[16], double qworld[16])
{
    double a[16], pinv[16], vinv[16];
    memset(a, 0, sizeof a);
    a[0] = a[5] = 1.0;
    a[10] = -h->proj[10];
    a[14] = h->proj[14];
    if (ortho)
        a[15] = 1.0;
    else
        a[11] = 1.0;
    vdi_mat4_invert(h->proj, pinv);
    vdi_mat4_invert(h->view, vinv);
    vdi_mat4_mul(pinv, a, qeye);
    vdi_mat4_mul(vinv, qeye, qworld);
}

/* vdi__upload_textures() of walk.c, as arrays. Returns 0. */
static int gpu_init(gpu *G, const vdi_image *img, uint32_t T)
{
    const vdi_header *g = &img->h;
    uint64_t lists = (uint64_t)g->width * g->height, p, i, n = 1, t, nonempty = 0;
    uint32_t *lf = malloc(sizeof *lf * (size_t)lists);
    double qeye[16];
    memset(G, 0, sizeof *G);
    G->W = g->width;
    G->H = g->height;
    G->T = T;
    G->gen_ortho = g->projection == VDI_ORTHOGRAPHIC;
    for (p = 0; p < lists; p++)
        nonempty += img->offsets[p + 1] > img->offsets[p];
    G->dep = malloc(sizeof *G->dep * 2 * (size_t)(1 + img->count + nonempty));
    G->col = malloc(sizeof *G->col * 4 * (size_t)(1 + img->count + nonempty));
    if (!lf || !G->dep || !G->col ||
        vdi__slabs_build(g->width, g->height, T, img->offsets, img->qseg, &G->sl) != 0)
        goto fail;
    G->ent = malloc(sizeof *G->ent * (size_t)(G->sl.entries + 1));
    G->flb = malloc(sizeof *G->flb * (size_t)(G->sl.entries + 1));
    if (!G->ent || !G->flb)
        goto fail;
    G->dep[0] = 65535;
    G->dep[1] = 0;
    G->zrange[0] = 65535.0f;
    G->zrange[1] = 0.0f;
    G->bbox[0] = (float)g->width;
    G->bbox[1] = (float)g->height;
    G->bbox[2] = G->bbox[3] = 0.0f;
    for (p = 0; p < lists; p++) {
        uint64_t b = img->offsets[p], e = img->offsets[p + 1];
        float x = (float)(p % g->width), y = (float)(p / g->width);
        lf[p] = 0;
        if (b == e)
            continue;
        if (e - b > G->maxlist)
            G->maxlist = (uint32_t)(e - b);
        G->zrange[0] = fminf(G->zrange[0], img->qseg[b].front);
        G->zrange[1] = fmaxf(G->zrange[1], img->qseg[e - 1].back);
        G->bbox[0] = fminf(G->bbox[0], x);
        G->bbox[1] = fminf(G->bbox[1], y);
        G->bbox[2] = fmaxf(G->bbox[2], x + 1.0f);
        G->bbox[3] = fmaxf(G->bbox[3], y + 1.0f);
        lf[p] = (uint32_t)n;
        for (i = b; i <= e; i++, n++) {
            const vdi_qsegment *q = &img->qseg[i < e ? i : b];
            G->dep[2 * n] = i < e ? q->front : 65535;
            G->dep[2 * n + 1] = i < e ? q->back : 0;
            G->col[4 * n] = q->r / 255.0f;
            G->col[4 * n + 1] = q->g / 255.0f;
            G->col[4 * n + 2] = q->b / 255.0f;
            G->col[4 * n + 3] = q->a / 255.0f;
        }
    }
    for (t = 0; t < (uint64_t)G->sl.tiles_x * G->sl.tiles_y; t++) {
        const vdi__slab_tile *tl = &G->sl.tile[t];
        uint64_t kk = tl->logk ? (uint64_t)1 << (tl->logk - 1) : 0, e;
        uint32_t x0 = (uint32_t)(t % G->sl.tiles_x) * T, y0 = (uint32_t)(t / G->sl.tiles_x) * T;
        for (e = 0; e < kk * T * T; e++) {
            uint32_t c = (uint32_t)(e % ((uint64_t)T * T)), x = x0 + c % T, y = y0 + c / T;
            uint64_t q = (uint64_t)y * g->width + x, j = G->sl.entry[tl->base + e];
            G->ent[tl->base + e] = 0;
            G->flb[tl->base + e] = 255.0f;
            if (x >= g->width || y >= g->height)
                continue;
            G->ent[tl->base + e] = lf[q] + (uint32_t)j;
            if (img->offsets[q] + j < img->offsets[q + 1])
                G->flb[tl->base + e] = (float)(((uint64_t)img->qseg[img->offsets[q] + j].front -
                                               tl->zlo) * 255u / ((uint64_t)tl->zr + 1u));
        }
    }
    G->grid[0] = (float)g->width;
    G->grid[1] = (float)g->height;
    G->grid[2] = (float)g->depth_near;
    G->grid[3] = (float)((g->depth_far - g->depth_near) / 65535.0);
    q_maps(g, G->gen_ortho, qeye, G->qworld);
    for (i = 0; i < 16; i++)
        G->geye[i] = (float)qeye[i];
    free(lf);
    return 0;
fail:
    free(lf);
    gpu_free(G);
    return -1;
}

/* GLSL's mat4 * vec4 (column-major). */
static void mulv(const float *m, const float v[4], float out[4])
{
    int i;
    for (i = 0; i < 4; i++)
        out[i] = m[i] * v[0] + m[4 + i] * v[1] + m[8 + i] * v[2] + m[12 + i] * v[3];
}

static float stepf(float edge, float x) { return x < edge ? 0.0f : 1.0f; }
static float signf(float x) { return x > 0.0f ? 1.0f : (x < 0.0f ? -1.0f : 0.0f); }
static float clampf(float x, float a, float b) { return x < a ? a : (x > b ? b : x); }
static float mixf(float a, float b, float t) { return a + (b - a) * t; }
static float len3(const float *v) { return sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

static void cut(float r[2], float g0, float g1)
{
    if (g1 > 0.0f)
        r[0] = fmaxf(r[0], -g0 / g1);
    else if (g1 < 0.0f)
        r[1] = fminf(r[1], -g0 / g1);
    else if (g0 < 0.0f)
        r[1] = -BIG;
}

/* walk.frag's crossing(), per axis. */
static float crossing(float bnd, float tcur, float thi, float stp, float A0, float A1, float w0,
                      float w1)
{
    float ha = stp * (bnd * (w0 + tcur * w1) - (A0 + tcur * A1));
    float hb = stp * (bnd * (w0 + thi * w1) - (A0 + thi * A1));
    float past = fabsf(stp) * (1.0f - stepf(EPS, ha));
    float meets = fabsf(stp) * (1.0f - stepf(EPS, hb)) * (1.0f - past);
    return past * tcur + meets * (tcur + (thi - tcur) * ha / (meets * (ha - hb) + (1.0f - meets))) +
           (1.0f - past - meets) * BIG;
}

/* walk.frag for the fragment whose varyings are qn4, qf4. */
static void walk(const gpu *G, const float u_eyeq[16], float u_tfar, int new_ortho,
                 const float en4[4], float out[4])
{
    float qn[4], dq[4], W = G->grid[0], H = G->grid[1], w0, w1, A0[2], A1[2], z0, z1;
    float r[2], acc[4] = { 0, 0, 0, 0 }, tlo, thi, lray, ps[2], pe[2];
    float stp[2], cell[2], zpar, iz, zmid, fwd, T = (float)G->T, tcur, n4[4], d4[4];
    int k, a;
    uint32_t it;
    for (k = 0; k < 3; k++)
        n4[k] = en4[k] / en4[3];
    n4[3] = 1.0f;
    if (new_ortho) {
        d4[0] = d4[1] = d4[3] = 0.0f;
        d4[2] = -1.0f;
        lray = 1.0f;
    } else {
        d4[0] = n4[0];
        d4[1] = n4[1];
        d4[2] = n4[2];
        d4[3] = 0.0f;
        lray = len3(d4);
    }
    mulv(u_eyeq, n4, qn);
    mulv(u_eyeq, d4, dq);
    r[0] = 0.0f;
    r[1] = u_tfar;
    w0 = G->gen_ortho ? 1.0f : qn[2];
    w1 = G->gen_ortho ? 0.0f : dq[2];
    A0[0] = (qn[0] + w0) * (0.5f * W);
    A0[1] = (w0 - qn[1]) * (0.5f * H);
    A1[0] = (dq[0] + w1) * (0.5f * W);
    A1[1] = (w1 - dq[1]) * (0.5f * H);
    z0 = (qn[2] - G->grid[2]) / G->grid[3];
    z1 = dq[2] / G->grid[3];
    cut(r, A0[0] - G->bbox[0] * w0, A1[0] - G->bbox[0] * w1);
    cut(r, G->bbox[2] * w0 - A0[0], G->bbox[2] * w1 - A1[0]);
    cut(r, A0[1] - G->bbox[1] * w0, A1[1] - G->bbox[1] * w1);
    cut(r, G->bbox[3] * w0 - A0[1], G->bbox[3] * w1 - A1[1]);
    cut(r, z0 - (G->zrange[0] - 1.0f), z1);
    cut(r, (G->zrange[1] + 1.0f) - z0, -z1);
    memset(out, 0, 4 * sizeof *out);
    if (!(r[0] < r[1]))
        return;
    for (a = 0; a < 2; a++)
        A0[a] += r[0] * A1[a];
    w0 += r[0] * w1;
    z0 += r[0] * z1;
    tlo = 0.0f;
    thi = r[1] - r[0];
    for (a = 0; a < 2; a++) {
        ps[a] = (A0[a] + tlo * A1[a]) / (w0 + tlo * w1);
        pe[a] = (A0[a] + thi * A1[a]) / (w0 + thi * w1);
        stp[a] = signf(pe[a] - ps[a]) * stepf(CELL_TOL, fabsf(pe[a] - ps[a]));
        cell[a] = clampf(floorf(ps[a] + (stp[a] + (1.0f - fabsf(stp[a]))) * CELL_TOL), 0.0f,
                         (a ? H : W) - 1.0f);
    }
    zpar = 1.0f - stepf(1.0e-4f, fabsf(z1 * (thi - tlo)));
    iz = 1.0f / (z1 + zpar);
    zmid = z0 + 0.5f * (tlo + thi) * z1;
    fwd = stepf(0.0f, z1);
    tcur = tlo;
    for (it = 0; it < G->W + G->H + 2u; it++) {
        float tile[2], te[2], tb[2], tx, tn, zt0, zt1, zlo, zr, logk, za, zb, zmin, zmax, kk, slab;
        const vdi__slab_tile *tl;
        uint64_t eidx;
        float n, flb;
        for (a = 0; a < 2; a++)
            tile[a] = floorf(cell[a] / T);
        tl = &G->sl.tile[(uint64_t)tile[1] * G->sl.tiles_x + (uint64_t)tile[0]];
        logk = tl->logk;
        zlo = tl->zlo;
        zr = tl->zr + 1.0f;
        for (a = 0; a < 2; a++)
            te[a] = crossing(tile[a] * T + stepf(0.5f, stp[a]) * T, tcur, thi, stp[a], A0[a],
                             A1[a], w0, w1);
        tx = fminf(fminf(te[0], te[1]), thi);
        zt0 = z0 + tcur * z1;
        zt1 = z0 + tx * z1;
        if (logk < 0.5f || fmaxf(zt0, zt1) < zlo - 1.0f || fminf(zt0, zt1) > zlo + zr) {
            if (tx >= thi)
                break;
            for (a = 0; a < 2; a++) {
                float m = stepf(te[a], tx), p = (A0[a] + tx * A1[a]) / (w0 + tx * w1);
                float inside = clampf(floorf(p), tile[a] * T, tile[a] * T + T - 1.0f);
                cell[a] = m * (tile[a] * T + stepf(0.5f, stp[a]) * (T + 1.0f) - 1.0f) +
                          (1.0f - m) * inside;
            }
            tcur = tx;
            if (cell[0] < 0.0f || cell[1] < 0.0f || cell[0] > W - 0.5f || cell[1] > H - 0.5f)
                break;
            continue;
        }
        for (a = 0; a < 2; a++)
            tb[a] = crossing(cell[a] + stepf(0.5f, stp[a]), tcur, thi, stp[a], A0[a], A1[a], w0,
                             w1);
        tn = fminf(fminf(tb[0], tb[1]), thi);
        za = z0 + tcur * z1;
        zb = z0 + tn * z1;
        zmin = fminf(za, zb);
        zmax = fmaxf(za, zb) + 1.0f / 64.0f;
        kk = exp2f(logk - 1.0f);
        slab = clampf(floorf((zmin - zlo) * kk / zr), 0.0f, kk - 1.0f);
        eidx = tl->base + (uint64_t)((slab * T + (cell[1] - tile[1] * T)) * T +
                                     (cell[0] - tile[0] * T));
        n = (float)G->ent[eidx];
        flb = zlo + G->flb[eidx] * zr / 255.0f;
        if (tn > tcur && flb <= zmax) {
            float icos, scale, cc[4] = { 0, 0, 0, 0 };
            uint32_t j;
            if (G->gen_ortho) {
                icos = len3(G->geye + 8);
            } else {
                float nd[4], ge[4];
                nd[0] = (cell[0] + 0.5f) * 2.0f / W - 1.0f;
                nd[1] = 1.0f - (cell[1] + 0.5f) * 2.0f / H;
                nd[2] = 1.0f;
                nd[3] = 0.0f;
                mulv(G->geye, nd, ge);
                icos = len3(ge);
            }
            scale = lray / (icos * G->grid[3]);
            for (j = 0; j < G->maxlist; j++) {
                uint64_t x = (uint64_t)n + j;
                float cf = G->dep[2 * x], cb = G->dep[2 * x + 1], uz0, uz1, ua, ub, inpar, ca, l2;
                float thin, crosses, opaque, len, lmu, e, kappa, sc[4];
                const float *c = G->col + 4 * x;
                if (cf > cb || cf > zmax)
                    break;
                uz0 = (cf - z0) * iz;
                uz1 = (cb - z0) * iz;
                ua = fmaxf(fminf(uz0, uz1), tcur);
                ub = fminf(fmaxf(uz0, uz1), tn);
                inpar = stepf(cf, zmid) * (1.0f - stepf(cb, zmid));
                ca = floorf(c[3] * 255.0f + 0.5f);
                l2 = ca < 0.5f ? 0.0f
                               : (ca > 254.5f ? -24.0f : -exp2f(-12.0f + (ca - 1.0f) * 0.06160064f));
                thin = stepf(cb, cf);
                crosses = thin * (1.0f - zpar) * stepf(tcur, uz0) * (1.0f - stepf(tn, uz0)) +
                          (1.0f - thin) * mixf(1.0f - stepf(ub, ua), inpar, zpar);
                opaque = stepf(254.5f, ca);
                len = mixf(fmaxf(ub - ua, 0.0f), (tn - tcur) * inpar, zpar);
                lmu = fminf(len * scale / fmaxf(cb - cf, 1.0f), 2048.0f);
                e = fmaxf(thin, opaque) * crosses + (1.0f - fmaxf(thin, opaque)) * lmu;
                kappa = 1.0f - exp2f(l2 * e);
                sc[0] = c[0] * kappa;
                sc[1] = c[1] * kappa;
                sc[2] = c[2] * kappa;
                sc[3] = kappa;
                for (k = 0; k < 4; k++)
                    cc[k] = fwd * (cc[k] + (1.0f - cc[3]) * sc[k]) +
                            (1.0f - fwd) * (sc[k] + (1.0f - kappa) * cc[k]);
            }
            {
                float ca3 = acc[3];
                for (k = 0; k < 4; k++)
                    acc[k] += (1.0f - ca3) * cc[k];
            }
        }
        if (tn >= thi || acc[3] > OPAQUE_AT)
            break;
        for (a = 0; a < 2; a++)
            cell[a] += stepf(tb[a], tn) * stp[a];
        tcur = tn;
        if (cell[0] < 0.0f || cell[1] < 0.0f || cell[0] > W - 0.5f || cell[1] > H - 0.5f)
            break;
    }
    memcpy(out, acc, sizeof acc);
}

/* A random new camera of kind 0 (perspective, 1.5 to 4 radii), 1 (inside
 * the volume, 0.3 to 0.8 radii), 2 (behind the generating eye) or 3
 * (orthographic), looking at a random point of the volume. */
static void random_pose(const vdi_header *g, int kind, double view[16], double proj[16])
{
    double c[3], r = 0.0, eye[3], at[3], geye[3];
    double th = 6.2831853 * scene_rnd(), ph = 1.2 * (scene_rnd() - 0.5);
    double dist = kind == 1 ? 0.3 + 0.5 * scene_rnd() : 1.5 + 2.5 * scene_rnd();
    int k;
    for (k = 0; k < 3; k++) {
        c[k] = 0.5 * (g->bounds_min[k] + g->bounds_max[k]);
        r += 0.25 * (g->bounds_max[k] - g->bounds_min[k]) * (g->bounds_max[k] - g->bounds_min[k]);
    }
    r = sqrt(r);
    for (k = 0; k < 3; k++)
        at[k] = g->bounds_min[k] + scene_rnd() * (g->bounds_max[k] - g->bounds_min[k]);
    vdi_view_eye(g->view, geye);
    for (k = 0; k < 3; k++)
        eye[k] = c[k];
    eye[0] += dist * r * cos(th) * cos(ph);
    eye[1] += dist * r * sin(th) * cos(ph);
    eye[2] += dist * r * sin(ph);
    if (kind == 2)
        for (k = 0; k < 3; k++)
            eye[k] = geye[k] + (geye[k] - c[k]) * (0.2 + scene_rnd());
    vdi_mat4_lookat(eye, at, g->up, view);
    if (kind == 3)
        vdi_mat4_ortho(-r, r, -r, r, 0.01 * r, 20.0 * r, proj);
    else
        vdi_mat4_perspective(50.0, (double)g->width / g->height, 0.01 * r, 20.0 * r, proj);
}

/* The model's image of one view against the CPU references (refs, made
 * for it); returns the worst pixel error, counts pixels with data and
 * ties. */
static double view_error(const gpu *G, const double view[16], const double proj[16],
                         const float *refs, const char *what, int pose, long *n, long *ties,
                         long *between)
{
    double m[16], minv[16], pinv[16], worst = 0.0, zn, zf;
    float u_eyeq[16], u_ndceye[16], u_tfar;
    uint32_t w = G->W, h = G->H, px, py;
    int k, new_ortho = proj[15] == 1.0;
    vdi_mat4_mul(view, G->qworld, m);
    vdi_mat4_invert(m, minv);
    vdi_mat4_invert(proj, pinv);
    for (k = 0; k < 16; k++) {
        u_eyeq[k] = (float)minv[k];
        u_ndceye[k] = (float)pinv[k];
    }
    /* runtime.c: near and far from the projection */
    zn = new_ortho ? (proj[14] + 1.0) / proj[10] : proj[14] / (proj[10] - 1.0);
    zf = new_ortho ? (proj[14] - 1.0) / proj[10] : proj[14] / (proj[10] + 1.0);
    u_tfar = (float)(new_ortho ? zf - zn : (zf - zn) / zn);
    for (py = 0; py < h; py++)
        for (px = 0; px < w; px++) {
            /* walk.vert at the pixel centre (GL's pixel rows run bottom up;
             * NDC y of row py from the top is 1 - (py + 0.5) 2 / h) */
            float nn[4], en[4], out[4];
            double px4[4], e;
            size_t pix = (size_t)py * w + px;
            nn[0] = -1.0f + (px + 0.5f) * 2.0f / w;
            nn[1] = 1.0f - (py + 0.5f) * 2.0f / h;
            nn[2] = -1.0f;
            nn[3] = 1.0f;
            mulv(u_ndceye, nn, en);
            walk(G, u_eyeq, u_tfar, new_ortho, en, out);
            for (k = 0; k < 4; k++)
                px4[k] = out[k];
            (void)scene_ref_nearest(px4, refs, (size_t)w * h, pix, &e);
            *ties += scene_ref_tie(refs, (size_t)w * h, pix, BOUND);
            if (e > BOUND && scene_ref_between(px4, refs, (size_t)w * h, pix, BOUND)) {
                (*between)++;
                e = 0.0;
            }
            CHECK(e <= BOUND && out[3] == out[3],
                  "tile %u, %s %d, pixel (%u, %u): walk %.6f %.6f %.6f %.6f, runtime-cpu "
                  "%.6f %.6f %.6f %.6f", G->T, what, pose, px, py, out[0], out[1], out[2], out[3],
                  refs[4 * pix], refs[4 * pix + 1], refs[4 * pix + 2], refs[4 * pix + 3]);
            worst = fmax(worst, e);
            *n += refs[4 * pix + 3] > 0.0f;
        }
    return worst;
}

int main(void)
{
    vdi_image *imgs[2];
    static const uint32_t tiles[4] = { 16, 8, 5, 1 };
    int s;
    imgs[0] = scene_synthetic(64, 48, 0, 0);
    imgs[1] = scene_synthetic(48, 40, 1, 1);
    if (!imgs[0] || !imgs[1])
        return 1;
    for (s = 0; s < 2; s++) {
        const vdi_header *g = &imgs[s]->h;
        uint32_t w = g->width, h = g->height;
        int npose = SCENE_POSES + RANDOM_POSES, pose, i;
        float *refs = malloc(sizeof *refs * 4 * (size_t)w * h * SCENE_REFS * (size_t)npose);
        double (*views)[2][16] = malloc(sizeof *views * (size_t)npose);
        vdi_cpu_options co;
        vdi_cpu_renderer *cr = NULL;
        memset(&co, 0, sizeof co);
        co.use_quantized = 1;
        if (!refs || !views || vdi_cpu_create(imgs[s], &co, &cr) != VDI_CPU_OK) {
            CHECK(0, "out of memory");
            return 1;
        }
        for (pose = 0; pose < npose; pose++) {
            if (pose < SCENE_POSES)
                (void)scene_pose(g, pose, w, h, views[pose][0], views[pose][1]);
            else
                random_pose(g, (pose - SCENE_POSES) % 4, views[pose][0], views[pose][1]);
            CHECK(scene_references(cr, views[pose][0], views[pose][1], w, h,
                                   refs + (size_t)pose * 4 * w * h * SCENE_REFS) == 0,
                  "pose %d: the CPU reference failed", pose);
        }
        for (i = 0; i < 4; i++) {
            gpu G;
            long n[2] = { 0, 0 }, t[2] = { 0, 0 }, b[2] = { 0, 0 };
            double worst[2] = { 0.0, 0.0 };
            if (gpu_init(&G, imgs[s], tiles[i]) != 0) {
                CHECK(0, "out of memory");
                continue;
            }
            for (pose = 0; pose < npose; pose++) {
                int rnd = pose >= SCENE_POSES;
                double e = view_error(&G, views[pose][0], views[pose][1],
                                      refs + (size_t)pose * 4 * w * h * SCENE_REFS,
                                      rnd ? "random pose" : "golden pose", pose, &n[rnd], &t[rnd],
                                      &b[rnd]);
                worst[rnd] = fmax(worst[rnd], e);
            }
            printf("walk model, %s generation, tile %2u: golden poses %ld pixels (%ld ties, %ld "
                   "between), max error %.3g; %d random poses %ld pixels (%ld ties, %ld between), "
                   "max error %.3g (bound %g)\n", s ? "orthographic grey" : "perspective RGBA",
                   tiles[i], n[0], t[0], b[0], worst[0], RANDOM_POSES, n[1], t[1], b[1], worst[1],
                   BOUND);
            CHECK(n[0] > 1000 && n[1] > 1000, "too few pixels with data: the test is weak");
            gpu_free(&G);
        }
        vdi_cpu_destroy(cr);
        free(refs);
        free(views);
    }
    vdi_image_destroy(imgs[0]);
    vdi_image_destroy(imgs[1]);
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("walk model: all checks passed (bound %g)\n", BOUND);
    return 0;
}
