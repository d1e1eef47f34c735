/* test_gles2_order.c — the O(L) list order of runtime-gles2 (order.c),
 * checked on the CPU against exact ray/box intersection at hundreds of
 * random eyes, including the extreme ones: in front of the generating
 * camera, beside it (exactly in its eye plane, w = 0), behind it (w < 0),
 * inside the volume, exactly on cell and depth planes, and orthographic new
 * cameras (eye directions, h = 0), for perspective and orthographic
 * generating cameras.
 *
 * Everything happens in the box-column space Q = (x_c, y_c, d, h) of
 * shaders/box.vert, which is a projective image of world space (lines to
 * lines, with every box constraint linear), so a view ray is the segment
 * K + t (B - K), t >= 0, from the eye point K to a point B (h = 1), or the
 * line B + u K from a direction eye K (h = 0, viewer at u = +inf).
 *
 * Checks, per ray: (1) every pair of boxes the ray crosses one after the
 * other is drawn in back-to-front order; (2) compositing "over" in the draw
 * order gives the front-to-back composite of the exact sorted crossings.
 * Also: every box is drawn exactly once with exactly its back faces
 * (g_f(K) > 0), as their silhouette hexagon when they are one face of each
 * pair (a triangulation of it, checked edge by edge), and the 16-bit runs give the same stream as the 32-bit
 * one with every index inside its block. */
#include "order.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

static uint64_t rng = 88172645463325252ull;
static double rnd(void)   /* [0, 1) */
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) * (1.0 / 9007199254740992.0);
}
static double rnd_in(double a, double b) { return a + (b - a) * rnd(); }

/* Boxes on the pixel grid of a w x h image (nc x nr cells: one list each). */
typedef struct scene {
    uint32_t w, h, nc, nr;
    int gen_ortho;
    double dnear, step;       /* depth of code 0, depth per code */
    uint64_t *offsets;
    vdi_qsegment *qs;
    uint64_t n;
} scene;

static void make_scene(scene *s, uint32_t w, uint32_t h, int gen_ortho)
{
    uint64_t p, cells, cap;
    s->w = w;
    s->h = h;
    s->nc = w;
    s->nr = h;
    cells = (uint64_t)s->nc * s->nr;
    cap = cells * 5 + 1;
    s->gen_ortho = gen_ortho;
    s->dnear = 2.0;
    s->step = 4.0 / 65535.0;
    s->offsets = calloc((size_t)cells + 1, sizeof *s->offsets);
    s->qs = calloc((size_t)cap, sizeof *s->qs);
    s->n = 0;
    for (p = 0; p < cells; p++) {
        int k, m = cells == 1 ? 4 : (int)(rnd() * 5.0);   /* 0..4 boxes, some lists empty */
        int code = (int)(rnd() * 6000.0);
        s->offsets[p] = s->n;
        for (k = 0; k < m; k++) {
            vdi_qsegment *q = &s->qs[s->n++];
            /* gaps, contiguous neighbours (back == next front) and thin
             * boxes (front == back) all occur */
            double g = rnd();
            /* (two thin boxes on one plane would have no defined order) */
            int after_thin = k > 0 && s->qs[s->n - 2].front == s->qs[s->n - 2].back;
            code += g < 0.3 && !after_thin ? 0 : 1 + (int)(rnd() * 9000.0);
            q->front = (uint16_t)code;
            code += rnd() < 0.2 ? 0 : 1 + (int)(rnd() * 9000.0);
            if (code > 65535)
                code = 65535;
            q->back = (uint16_t)code;
            q->r = (uint8_t)(rnd() * 256);
            q->g = (uint8_t)(rnd() * 256);
            q->b = (uint8_t)(rnd() * 256);
            q->a = (uint8_t)(1 + rnd() * 255);
        }
    }
    s->offsets[cells] = s->n;
}

/* The 6 constraints of box i of list p at Q, each >= 0 inside (the same
 * functions as shaders/box.vert, undivided). */
static void constraints(const scene *s, uint64_t p, uint64_t i, const double q[4], double g[6])
{
    /* the box's pixel [px0, px0 + 1) x [py0, py0 + 1) */
    double px0 = (double)(p % s->nc), py0 = (double)(p / s->nc);
    double px1 = px0 + 1.0, py1 = py0 + 1.0;
    double x0, x1, y0, y1;
    x0 = -1.0 + 2.0 * px0 / s->w;
    x1 = -1.0 + 2.0 * px1 / s->w;
    y1 = 1.0 - 2.0 * py0 / s->h;
    y0 = 1.0 - 2.0 * py1 / s->h;
    double df = s->dnear + s->qs[i].front * s->step, db = s->dnear + s->qs[i].back * s->step;
    double w = s->gen_ortho ? q[3] : q[2];
    g[0] = q[0] - x0 * w;
    g[1] = x1 * w - q[0];
    g[2] = q[1] - y0 * w;
    g[3] = y1 * w - q[1];
    g[4] = q[2] - df * q[3];
    g[5] = db * q[3] - q[2];
}

typedef struct hit {
    uint64_t box;
    double a, b;    /* parameter interval along the ray, in crossing order */
} hit;

/* Crossing interval of the ray R(t) = o + t dir over [tmin, tmax]; returns
 * 1 when the ray meets the closed box (a thin box in one point). */
static int cross(const scene *s, uint64_t p, uint64_t i, const double o[4],
                 const double dir[4], double tmin, double tmax, double *a, double *b)
{
    double go[6], gd[6], q1[4];
    int k;
    for (k = 0; k < 4; k++)
        q1[k] = o[k] + dir[k];
    constraints(s, p, i, o, go);
    constraints(s, p, i, q1, gd);
    for (k = 0; k < 6; k++) {
        double d = gd[k] - go[k];   /* g(o + t dir) = go + t d */
        if (d == 0.0) {
            /* parallel; lying in a face plane is grazing, of measure zero,
             * composited by no renderer in a defined way: not a crossing */
            if (go[k] <= 0.0)
                return 0;
        } else if (d > 0.0) {
            tmin = fmax(tmin, -go[k] / d);
        } else {
            tmax = fmin(tmax, -go[k] / d);
        }
    }
    *a = tmin;
    *b = tmax;
    return tmin <= tmax;
}

static int cmp_hit(const void *x, const void *y)
{
    const hit *p = x, *q = y;
    /* a thin box at another's entry plane is crossed first */
    if (p->a != q->a)
        return (p->a > q->a) - (p->a < q->a);
    return (p->b > q->b) - (p->b < q->b);
}

static hit *hits;
static uint64_t *pos;   /* draw position of every box */
static uint64_t *list_of;

/* Checks one ray; returns the number of boxes it crossed. */
static int check_ray(const scene *s, const double o[4], const double dir[4], double tmin,
                     double tmax, const char *what)
{
    uint64_t p, i;
    int n = 0, a, b;
    double cb[4] = { 0, 0, 0, 0 }, cf[4] = { 0, 0, 0, 0 }, T = 1.0;
    for (p = 0; p < (uint64_t)s->nc * s->nr; p++)
        for (i = s->offsets[p]; i < s->offsets[p + 1]; i++) {
            double ta, tb;
            /* A point eye exactly on a box's surface touches it at t = 0
             * in zero length: no piece of the ray, nothing to order. */
            if (cross(s, p, i, o, dir, tmin, tmax, &ta, &tb) &&
                !(tmin == 0.0 && tb <= 1e-12)) {
                hits[n].box = i;
                hits[n].a = ta;
                hits[n].b = tb;
                n++;
            }
        }
    qsort(hits, (size_t)n, sizeof *hits, cmp_hit);
    /* (1) A crossed entirely before B (allowing a touching end): B drawn
     * first. Pairs that only touch at one point in zero length are met by
     * the ray at the same place, in either order. */
    for (a = 0; a < n; a++)
        for (b = a + 1; b < n; b++) {
            double tol = 1e-9 * (1.0 + fabs(hits[b].a));
            if (hits[a].b <= hits[b].a + tol && hits[a].a < hits[b].a - tol &&
                hits[b].b > hits[a].b + tol)
                CHECK(pos[hits[a].box] > pos[hits[b].box],
                      "%s: box %llu (t %.9g..%.9g) is crossed before box %llu (t %.9g..%.9g) "
                      "but drawn first", what, (unsigned long long)hits[a].box, hits[a].a,
                      hits[a].b, (unsigned long long)hits[b].box, hits[b].a, hits[b].b);
        }
    /* (2) compositing: front to back over the sorted crossings against
     * "over" in draw order (kappa = alpha: the order is all that differs). */
    for (a = 0; a < n; a++) {
        const vdi_qsegment *q = &s->qs[hits[a].box];
        double al = q->a / 255.0;
        cf[0] += T * al * q->r / 255.0;
        cf[1] += T * al * q->g / 255.0;
        cf[2] += T * al * q->b / 255.0;
        T *= 1.0 - al;
    }
    cf[3] = 1.0 - T;
    {
        /* draw order: sort the crossings by decreasing draw position */
        int k, m;
        for (k = 1; k < n; k++)
            for (m = k; m > 0 && pos[hits[m - 1].box] < pos[hits[m].box]; m--) {
                hit t = hits[m];
                hits[m] = hits[m - 1];
                hits[m - 1] = t;
            }
        for (k = n - 1; k >= 0; k--) {   /* earliest drawn = last in this list */
            const vdi_qsegment *q = &s->qs[hits[k].box];
            double al = q->a / 255.0;
            cb[0] = al * q->r / 255.0 + (1.0 - al) * cb[0];
            cb[1] = al * q->g / 255.0 + (1.0 - al) * cb[1];
            cb[2] = al * q->b / 255.0 + (1.0 - al) * cb[2];
            cb[3] = al + (1.0 - al) * cb[3];
        }
    }
    for (a = 0; a < 4; a++)
        CHECK(fabs(cb[a] - cf[a]) < 1e-9, "%s: composite %d differs: %g vs %g",
              what, a, cb[a], cf[a]);
    return n;
}

static uint32_t *rows_buf, *cols_buf, *idx32;
static uint16_t *idx16;
static vdi__run *runs;

/* Whether the 12 corner numbers c are 4 triangles tiling the silhouette
 * hexagon of the corners other than a and 7 - a (what a box showing one
 * face of each pair is drawn as): every corner of the six used, a and 7 - a
 * unused, no degenerate triangle, each of the hexagon's 6 edges (box edges
 * not touching a or 7 - a) used once and any other edge twice (a
 * triangulated disc: 6 vertices, 9 edges, 4 triangles). */
static int hexagon_of(const uint32_t *c, unsigned a)
{
    unsigned use[8][8], i, j, t;
    memset(use, 0, sizeof use);
    for (t = 0; t < 4; t++)
        for (i = 0; i < 3; i++) {
            unsigned u = c[3 * t + i], v = c[3 * t + (i + 1) % 3];
            if (u == v || u == a || u == 7u - a)
                return 0;
            use[u < v ? u : v][u < v ? v : u]++;
        }
    for (i = 0; i < 8; i++)
        for (j = i + 1; j < 8; j++) {
            unsigned d = i ^ j;
            int boundary = (d == 1u || d == 2u || d == 4u) && i != a && j != a &&
                           i != 7u - a && j != 7u - a;
            if (use[i][j] != (boundary ? 1u : (use[i][j] ? 2u : 0u)))
                return 0;
        }
    return 1;
}

/* The back-face mask of a box that shows one face of each pair, its back
 * faces meeting at corner a (vdi__box_faces: face 0 has cx = 0, face 2
 * cy = 1, face 4 cz = 0). */
static unsigned corner_mask(unsigned a)
{
    return ((a & 1u) ? 2u : 1u) | ((a & 2u) ? 4u : 8u) | ((a & 4u) ? 32u : 16u);
}

/* Boxes of a stream in draw order, and what each is drawn as: the quads of
 * 6 indices of its faces (bit f of mask), or 12 indices of a silhouette
 * hexagon (hex: 1 + the lower of the two unused corners a, 7 - a, the
 * corner its back faces meet at seen from one side or the other: the
 * same outline). Anything else sets bit 6 (fails every check). */
static uint64_t stream_boxes(const uint32_t *idx, uint64_t n, uint64_t *seq, unsigned *mask,
                             unsigned *hex)
{
    uint64_t j = 0, m = 0;
    while (j < n) {
        uint64_t box = idx[j] / VDI__VERTICES_PER_BOX, e = j, g;
        uint32_t c[VDI__MAX_INDICES_PER_BOX];
        unsigned a;
        while (e < n && idx[e] / VDI__VERTICES_PER_BOX == box && e - j < VDI__MAX_INDICES_PER_BOX)
            e++;
        if (m == 0 || seq[m - 1] != box)
            seq[m++] = box;
        for (g = j; g < e; g++)
            c[g - j] = (uint32_t)(idx[g] - box * VDI__VERTICES_PER_BOX);
        if (e - j == VDI__INDICES_PER_HEXAGON)
            for (a = 0; a < 4; a++)
                if (hexagon_of(c, a))
                    hex[box] = 1u + a;
        if (hex[box]) {
            j = e;
            continue;
        }
        if ((e - j) % VDI__INDICES_PER_FACE)
            mask[box] |= 64u;
        /* which faces: the quads whose corners these are */
        for (g = j; g + VDI__INDICES_PER_FACE <= e; g += VDI__INDICES_PER_FACE) {
            unsigned f, k, found = 0;
            for (f = 0; f < 6; f++) {
                int same = 1;
                for (k = 0; k < 6; k++) {
                    static const int tri[6] = { 0, 1, 2, 0, 2, 3 };
                    if (c[g - j + k] != vdi__box_faces[f][tri[k]])
                        same = 0;
                }
                if (same) {
                    mask[box] |= 1u << f;
                    found = 1;
                }
            }
            if (!found)
                mask[box] |= 64u;
        }
        j = e;
    }
    return m;
}

static uint64_t *seq_buf;
static unsigned *mask_buf, *hex_buf;

/* Builds the order for eye k; checks that every box is drawn once, with
 * exactly its back faces (g_f(K) > 0), and the 16-bit runs. */
static void build_order(const scene *s, const double k[4], uint32_t block_boxes,
                        const char *what)
{
    vdi__order_key key;
    uint64_t n, j, nruns = 0, r, m, cap = s->n * VDI__MAX_INDICES_PER_BOX, p, i;
    vdi__order_plan(k, s->gen_ortho, s->w, s->h, s->dnear, s->step, &key);
    vdi__order_axis((int32_t)s->nr, key.r0, key.reverse, rows_buf);
    vdi__order_axis((int32_t)s->nc, key.c0, key.reverse, cols_buf);
    /* a too small array reports the size it needs */
    n = vdi__order_write(s->w, s->h, s->offsets, s->qs, rows_buf, cols_buf, &key, NULL, idx32,
                         s->n ? 1 : 0, block_boxes, NULL, NULL);
    CHECK(n % 3u == 0, "%s: the size needed is not whole triangles", what);
    n = vdi__order_write(s->w, s->h, s->offsets, s->qs, rows_buf, cols_buf, &key, NULL, idx32,
                         cap, block_boxes, NULL, NULL);
    for (j = 0; j < s->n; j++) {
        pos[j] = UINT64_MAX;
        mask_buf[j] = 0;
        hex_buf[j] = 0;
    }
    m = stream_boxes(idx32, n, seq_buf, mask_buf, hex_buf);
    for (j = 0; j < m; j++) {
        CHECK(seq_buf[j] < s->n && pos[seq_buf[j]] == UINT64_MAX,
              "%s: box %llu drawn twice or out of range", what, (unsigned long long)seq_buf[j]);
        if (seq_buf[j] < s->n)
            pos[seq_buf[j]] = j;
    }
    for (p = 0; p < (uint64_t)s->nc * s->nr; p++)
        for (i = s->offsets[p]; i < s->offsets[p + 1]; i++) {
            double g[6];
            unsigned want = 0, edge = 0, f;
            constraints(s, p, i, k, g);
            for (f = 0; f < 6; f++) {
                want |= (g[f] > 0.0 ? 1u : 0u) << f;
                /* an eye in a face's plane sees it edge-on: either way */
                edge |= (fabs(g[f]) <= 1e-9 * (1.0 + fabs(k[0]) + fabs(k[1]) + fabs(k[2]))
                             ? 1u : 0u) << f;
            }
            if (hex_buf[i]) {
                /* its silhouette: back faces one of each pair, meeting at
                 * an unused corner (edge-on faces either way) */
                unsigned a = hex_buf[i] - 1u;
                CHECK((corner_mask(a) & ~edge) == (want & ~edge) ||
                          (corner_mask(7u - a) & ~edge) == (want & ~edge),
                      "%s: box %llu is drawn as the hexagon without corners %u and %u, "
                      "its back faces are 0x%x", what, (unsigned long long)i, a, 7u - a, want);
            } else {
                CHECK((mask_buf[i] & ~edge) == (want & ~edge),
                      "%s: box %llu has faces 0x%x, its back faces are 0x%x", what,
                      (unsigned long long)i, mask_buf[i], want);
                /* one face of each pair (not edge-on) is drawn as a hexagon */
                CHECK(edge || !vdi__box_silhouette(want, (uint8_t[VDI__INDICES_PER_HEXAGON]){ 0 }),
                      "%s: box %llu shows 3 faces 0x%x, not drawn as its silhouette", what,
                      (unsigned long long)i, want);
            }
            /* a box with no back face is seen edge-on only: not drawn */
            if (!want)
                pos[i] = 0;
        }
    /* 16-bit: the same stream, every index inside its 65536-vertex block */
    n = vdi__order_write(s->w, s->h, s->offsets, s->qs, rows_buf, cols_buf, &key, idx16, NULL,
                         cap, block_boxes, runs, &nruns);
    CHECK(nruns <= vdi__order_max_runs(s->n, (uint64_t)s->nc * s->nr, block_boxes),
          "%s: %llu runs exceed the bound", what, (unsigned long long)nruns);
    {
        uint64_t seen = 0;
        for (r = 0; r < nruns; r++) {
            CHECK(runs[r].first == seen, "%s: run %llu is not contiguous", what,
                  (unsigned long long)r);
            for (j = 0; j < runs[r].count; j++, seen++) {
                uint64_t e = runs[r].first + j;
                CHECK(idx16[e] < block_boxes * VDI__VERTICES_PER_BOX,
                      "%s: 16-bit index beyond its block", what);
                CHECK((uint64_t)runs[r].block * block_boxes * VDI__VERTICES_PER_BOX + idx16[e] ==
                          idx32[e], "%s: 16-bit stream differs at %llu", what,
                      (unsigned long long)e);
            }
        }
        CHECK(seen == n, "%s: 16-bit runs cover %llu of %llu indices", what,
              (unsigned long long)seen, (unsigned long long)n);
    }
}

/* A random point inside a random box (h = 1), or of the volume's columns. */
static void random_target(const scene *s, double q[4])
{
    uint64_t p, i;
    double xn, yn, d;
    do {
        p = (uint64_t)(rnd() * s->nc * s->nr);
    } while (s->offsets[p] == s->offsets[p + 1] && rnd() < 0.9);
    xn = -1.0 + 2.0 * ((double)(p % s->nc) + rnd()) / s->w;
    yn = 1.0 - 2.0 * ((double)(p / s->nc) + rnd()) / s->h;
    if (s->offsets[p] != s->offsets[p + 1]) {
        i = s->offsets[p] + (uint64_t)(rnd() * (double)(s->offsets[p + 1] - s->offsets[p]));
        d = s->dnear + (s->qs[i].front + rnd() * (s->qs[i].back - s->qs[i].front)) * s->step;
    } else {
        d = s->dnear + rnd() * 65535.0 * s->step;
    }
    q[0] = xn * (s->gen_ortho ? 1.0 : d);
    q[1] = yn * (s->gen_ortho ? 1.0 : d);
    q[2] = d;
    q[3] = 1.0;
}

/* The eye of one pose. Kinds: 0 in front, 1 behind (w < 0), 2 exactly in
 * the generating eye plane (w = 0; ortho generation: its analogue h = 0 is
 * kind 4), 3 inside the volume, 4 direction (orthographic new camera),
 * 5 on cell and depth planes exactly, 6 direction with d = 0 exactly. */
static void random_eye(const scene *s, int kind, double k[4])
{
    double d = s->dnear + rnd_in(-1.0, 5.0);
    double xn = rnd_in(-3.0, 3.0), yn = rnd_in(-3.0, 3.0);
    switch (kind) {
    case 0: d = rnd_in(0.05, s->dnear + 4.0); break;
    case 1: d = -rnd_in(0.05, 6.0); break;
    case 2: d = 0.0; break;
    case 3:
        d = s->dnear + rnd_in(0.0, 4.0);
        xn = rnd_in(-1.0, 1.0);
        yn = rnd_in(-1.0, 1.0);
        break;
    case 5: {
        uint64_t i = (uint64_t)(rnd() * (double)s->n);
        d = s->dnear + (rnd() < 0.5 ? s->qs[i].front : s->qs[i].back) * s->step;
        xn = -1.0 + 2.0 * floor(rnd() * (s->nc + 1)) / s->w;
        yn = 1.0 - 2.0 * floor(rnd() * (s->nr + 1)) / s->h;
        break;
    }
    default: break;
    }
    if (kind == 4 || kind == 6) {
        /* a direction towards the viewer, any orientation */
        k[0] = rnd_in(-1.0, 1.0);
        k[1] = rnd_in(-1.0, 1.0);
        k[2] = kind == 6 ? 0.0 : rnd_in(-1.0, 1.0);
        k[3] = 0.0;
        return;
    }
    if (s->gen_ortho) {
        k[0] = xn;
        k[1] = yn;
    } else {
        /* in perspective, w = d: a point at NDC (xn, yn); at d = 0 the
         * eye plane itself (any x_c, y_c) */
        k[0] = d != 0.0 ? xn * d : rnd_in(-2.0, 2.0);
        k[1] = d != 0.0 ? yn * d : rnd_in(-2.0, 2.0);
    }
    k[2] = d;
    k[3] = 1.0;
}

static int run_scene(uint32_t w, uint32_t h, int gen_ortho, int poses, int rays)
{
    scene s;
    int pose, total = 0, multi = 0;
    make_scene(&s, w, h, gen_ortho);
    hits = calloc((size_t)s.n + 1, sizeof *hits);
    pos = calloc((size_t)s.n + 1, sizeof *pos);
    list_of = NULL;
    rows_buf = calloc(s.nr, sizeof *rows_buf);
    cols_buf = calloc(s.nc, sizeof *cols_buf);
    idx32 = calloc((size_t)s.n * VDI__MAX_INDICES_PER_BOX + 1, sizeof *idx32);
    idx16 = calloc((size_t)s.n * VDI__MAX_INDICES_PER_BOX + 1, sizeof *idx16);
    seq_buf = calloc((size_t)s.n + 1, sizeof *seq_buf);
    mask_buf = calloc((size_t)s.n + 1, sizeof *mask_buf);
    hex_buf = calloc((size_t)s.n + 1, sizeof *hex_buf);
    runs = calloc((size_t)vdi__order_max_runs(s.n, (uint64_t)s.nc * s.nr, 3) + 1, sizeof *runs);
    for (pose = 0; pose < poses; pose++) {
        int kind = pose % 7, r;
        double k[4];
        char what[96];
        random_eye(&s, kind, k);
        snprintf(what, sizeof what, "%s gen, pose %d (kind %d, K = %.4g %.4g %.4g %.4g)",
                 gen_ortho ? "ortho" : "persp", pose, kind, k[0], k[1], k[2], k[3]);
        /* 3 boxes per block: the 16-bit path splits often */
        build_order(&s, k, 3, what);
        for (r = 0; r < rays; r++) {
            double b[4], dir[4];
            int c, n;
            random_target(&s, b);
            if (k[3] == 0.0) {
                /* from the viewer (u = +inf) towards -K: o = B, t = -u */
                for (c = 0; c < 4; c++)
                    dir[c] = -k[c];
                n = check_ray(&s, b, dir, -1e6, 1e6, what);
            } else {
                for (c = 0; c < 4; c++)
                    dir[c] = b[c] - k[c];
                n = check_ray(&s, k, dir, 0.0, 1e6, what);
            }
            total++;
            multi += n > 1;
        }
    }
    printf("%ux%u: %s generating camera: %llu boxes, %d poses, %d rays "
           "(%d crossing 2+ boxes)\n", w, h, gen_ortho ? "orthographic" : "perspective",
           (unsigned long long)s.n, poses, total, multi);
    free(s.offsets);
    free(s.qs);
    free(hits);
    free(pos);
    free(rows_buf);
    free(cols_buf);
    free(idx32);
    free(idx16);
    free(seq_buf);
    free(mask_buf);
    free(hex_buf);
    free(runs);
    return multi;
}

static void test_axis(void)
{
    uint32_t seq[7];
    /* eye in cell 2 of 7: far to near on each side, then 2 */
    vdi__order_axis(7, 2, 0, seq);
    CHECK(seq[0] == 0 && seq[1] == 1 && seq[2] == 6 && seq[3] == 5 && seq[4] == 4 &&
              seq[5] == 3 && seq[6] == 2, "axis order for c0 = 2");
    vdi__order_axis(7, -1, 0, seq);
    CHECK(seq[0] == 6 && seq[6] == 0, "axis order, eye before the grid");
    vdi__order_axis(7, 7, 0, seq);
    CHECK(seq[0] == 0 && seq[6] == 6, "axis order, eye after the grid");
    vdi__order_axis(7, 2, 1, seq);
    CHECK(seq[0] == 2 && seq[6] == 0, "reversed axis order");
}

int main(void)
{
    int multi = 0;
    test_axis();
    multi += run_scene(9, 7, 0, 350, 60);
    multi += run_scene(6, 11, 1, 210, 60);
    multi += run_scene(1, 1, 0, 28, 20);
    multi += run_scene(30, 22, 0, 210, 60);
    multi += run_scene(17, 25, 1, 140, 60);
    CHECK(multi > 1000, "too few rays crossed several boxes (%d): the test is weak", multi);
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("order: all checks passed\n");
    return 0;
}
