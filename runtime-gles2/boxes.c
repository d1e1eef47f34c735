/* boxes.c — the box path of the GLES2 runtime: its geometry, its order,
 * its program and its draw.
 *
 * The box path draws one box per supersegment on the pixel grid (order.h).
 * Per box: 8 vertices (its corners) of 12 bytes (RGBA layout) or 10
 * (grey): the cell and corner bits (2 x u16), the corner's depth code and
 * the other face's code (2 x u16; front and back are their min and max)
 * and the colour bytes (4 or 2 x u8). Without vertex texture fetch
 * (optional in ES 2.0) every corner must carry its box's data. The index
 * stream, rewritten per view in back-to-front order, has 12 indices for
 * the usual box (its silhouette hexagon). */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define VDI__STAGING_BOXES 16384u

int vdi__make_box_program(vdi_gles2 *r, box_program *bp, vdi__shader_id fs,
                          unsigned variant)
{
    bp->prog = vdi__link(r, VDI__SH_BOX_VERT, fs, variant, 0);
    if (!bp->prog)
        return 0;
    bp->u_clip = r->gl.GetUniformLocation(bp->prog, "u_clip");
    bp->u_eye = r->gl.GetUniformLocation(bp->prog, "u_eye");
    bp->u_geye = r->gl.GetUniformLocation(bp->prog, "u_geye");
    bp->u_k = r->gl.GetUniformLocation(bp->prog, "u_k");
    bp->u_grid = r->gl.GetUniformLocation(bp->prog, "u_grid");
    bp->u_near = r->gl.GetUniformLocation(bp->prog, "u_near");
    bp->u_far = r->gl.GetUniformLocation(bp->prog, "u_far");
    bp->u_vp = r->gl.GetUniformLocation(bp->prog, "u_vp");
    bp->u_cx = r->gl.GetUniformLocation(bp->prog, "u_cx");
    bp->u_cy = r->gl.GetUniformLocation(bp->prog, "u_cy");
    bp->u_ex = r->gl.GetUniformLocation(bp->prog, "u_ex");
    bp->u_ey = r->gl.GetUniformLocation(bp->prog, "u_ey");
    bp->u_push = r->gl.GetUniformLocation(bp->prog, "u_push");
    return 1;
}

/* ---- geometry -------------------------------------------------------------- */

/* Writes the 8 corners of every box of cells [p0, p1) (spec §5: list p is
 * pixel (p mod W, p div W); tile p likewise on the tile grid). */
static void write_vertices(const vdi_gles2 *r, uint64_t p0, uint64_t p1,
                           uint8_t *out)
{
    uint64_t p, i;
    unsigned c;
    for (p = p0; p < p1; p++) {
        uint16_t px = (uint16_t)(p % r->width), py = (uint16_t)(p / r->width);
        for (i = r->offsets[p]; i < r->offsets[p + 1]; i++) {
            const vdi_qsegment *q = &r->qs[i];
            for (c = 0; c < VDI__VERTICES_PER_BOX; c++) {
                uint16_t v[4];
                v[0] = (uint16_t)(px | ((c & 1u) << 15));
                v[1] = (uint16_t)(py | (((c >> 1) & 1u) << 15));
                v[2] = (c & 4u) ? q->back : q->front;
                v[3] = (c & 4u) ? q->front : q->back;
                memcpy(out, v, sizeof v);
                out[8] = q->r;   /* grey: L == r == g == b */
                out[9] = r->grey ? q->a : q->g;
                if (!r->grey) {
                    out[10] = q->b;
                    out[11] = q->a;
                }
                out += r->stride;
            }
        }
    }
}

vdi_gles2_result vdi__upload_geometry(vdi_gles2 *r)
{
    uint64_t vbytes = r->total * VDI__VERTICES_PER_BOX * r->stride;
    uint64_t ibytes = r->index_cap * (r->idx32 ? 4u : 2u);
    uint64_t cap = VDI__STAGING_BOXES, p = 0, done = 0;
    uint8_t *staging;
    vdi_gles2_result res;
    /* The staging buffer must hold the boxes of the fullest list. */
    for (p = 0; p < r->lists; p++)
        if (r->offsets[p + 1] - r->offsets[p] > cap)
            cap = r->offsets[p + 1] - r->offsets[p];
    p = 0;
    if (vbytes > 0x7fffffffu || ibytes > 0x7fffffffu)
        return VDI_GLES2_ERR_LIMIT;   /* GLsizeiptr of a 32-bit device */
    staging = (uint8_t *)malloc((size_t)(cap * VDI__VERTICES_PER_BOX * r->stride) + 1);
    if (!staging)
        return VDI_GLES2_ERR_NOMEM;
    r->gl.GenBuffers(1, &r->vbo);
    r->gl.BindBuffer(GL_ARRAY_BUFFER, r->vbo);
    r->gl.BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(vbytes ? vbytes : 1), NULL, GL_STATIC_DRAW);
    if ((res = vdi__gl_result(r)) != VDI_GLES2_OK) {
        free(staging);
        return res;
    }
    while (p < r->lists) {
        uint64_t p1 = p, n = 0;
        while (p1 < r->lists && n + (r->offsets[p1 + 1] - r->offsets[p1]) <= cap) {
            n += r->offsets[p1 + 1] - r->offsets[p1];
            p1++;
        }
        write_vertices(r, p, p1, staging);
        if (n)
            r->gl.BufferSubData(GL_ARRAY_BUFFER,
                                (GLintptr)(done * VDI__VERTICES_PER_BOX * r->stride),
                                (GLsizeiptr)(n * VDI__VERTICES_PER_BOX * r->stride), staging);
        done += n;
        p = p1;
    }
    free(staging);
    /* The index buffer is allocated once; each view rewrites it in place
     * (a fresh glBufferData per frame is what is slow). */
    r->gl.GenBuffers(1, &r->ibo);
    r->gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->ibo);
    r->gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(ibytes ? ibytes : 1), NULL,
                     GL_DYNAMIC_DRAW);
    return vdi__gl_result(r);
}

/* ---- per view ------------------------------------------------------------------- */

/* Grows the index arrays (CPU and GPU) to hold `need` indices: only when
 * a view sees more than 3 faces of many boxes (the eye inside their slabs),
 * never per frame once grown. */
static vdi_gles2_result grow_indices(vdi_gles2 *r, uint64_t need)
{
    uint64_t cap = need + need / 4;
    size_t bytes;
    void *p;
    vdi_gles2_result res;
    if (cap > r->total * VDI__MAX_INDICES_PER_BOX)
        cap = r->total * VDI__MAX_INDICES_PER_BOX;
    bytes = (size_t)(cap * (r->idx32 ? 4u : 2u));
    if ((uint64_t)bytes != cap * (r->idx32 ? 4u : 2u) || bytes > 0x7fffffffu)
        return VDI_GLES2_ERR_LIMIT;
    p = realloc(r->indices, bytes ? bytes : 1);
    if (!p)
        return VDI_GLES2_ERR_NOMEM;
    r->indices = p;
    r->gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->ibo);
    r->gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)bytes, NULL, GL_DYNAMIC_DRAW);
    if ((res = vdi__gl_result(r)) != VDI_GLES2_OK)
        return res;
    r->index_cap = cap;
    return VDI_GLES2_OK;
}

static vdi_gles2_result write_order(vdi_gles2 *r)
{
    double t0 = vdi__now_ms(), t1;
    uint64_t need;
    vdi_gles2_result res;
    vdi__order_axis((int32_t)r->height, r->key.r0, r->key.reverse, r->rows);
    vdi__order_axis((int32_t)r->width, r->key.c0, r->key.reverse, r->cols);
    for (;;) {
        need = vdi__order_write(r->width, r->height, r->offsets, r->qs, r->rows, r->cols,
                                &r->key, r->idx32 ? NULL : (uint16_t *)r->indices,
                                r->idx32 ? (uint32_t *)r->indices : NULL, r->index_cap,
                                r->block_boxes, r->runs, &r->nruns);
        if (need <= r->index_cap)
            break;
        if ((res = grow_indices(r, need)) != VDI_GLES2_OK) {
            r->nindices = 0;
            r->nruns = 0;
            return res;
        }
    }
    r->nindices = need;
    t1 = vdi__now_ms();
    if (r->nindices) {
        r->gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->ibo);
        r->gl.BufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0,
                            (GLsizeiptr)(r->nindices * (r->idx32 ? 4u : 2u)), r->indices);
    }
    r->st.order_ms = t1 - t0;
    r->st.upload_ms = vdi__now_ms() - t1;
    return DEBUG_CHECK(r);
}

/* The order of the view whose eye in Q is k (vdi_gles2_set_view). */
vdi_gles2_result vdi__boxes_order(vdi_gles2 *r, const double k[4])
{
    vdi__order_key key;
    vdi__order_plan(k, r->gen_ortho, r->width, r->height, r->h.depth_near,
                    (r->h.depth_far - r->h.depth_near) / 65535.0, &key);
    /* Only the work the view change needs: the order depends on the eye's
     * cell, its side of the generating eye plane and its depth code. */
    if (r->have_key && key.r0 == r->key.r0 && key.c0 == r->key.c0 &&
        key.reverse == r->key.reverse && key.t == r->key.t) {
        r->st.reordered = 0;
        r->st.order_ms = 0.0;
        r->st.upload_ms = 0.0;
        return VDI_GLES2_OK;
    }
    r->key = key;
    r->have_key = 1;
    r->st.reordered = 1;
    return write_order(r);
}

void vdi__bind_box_program(vdi_gles2 *r, const box_program *bp)
{
    r->gl.UseProgram(bp->prog);
    r->gl.UniformMatrix4fv(bp->u_clip, 1, GL_FALSE, r->u_clip);
    r->gl.UniformMatrix4fv(bp->u_eye, 1, GL_FALSE, r->u_eye);
    r->gl.UniformMatrix4fv(bp->u_geye, 1, GL_FALSE, r->u_geye);
    r->gl.Uniform4f(bp->u_k, r->u_k[0], r->u_k[1], r->u_k[2], r->u_k[3]);
    r->gl.Uniform4f(bp->u_grid, r->u_grid[0], r->u_grid[1], r->u_grid[2], r->u_grid[3]);
    if (bp->u_near >= 0)
        r->gl.Uniform1f(bp->u_near, r->u_near);
    if (bp->u_far >= 0)
        r->gl.Uniform1f(bp->u_far, r->u_far);
    if (bp->u_vp >= 0) {
        /* window -> NDC of the viewport drawn into (the target's, or the
         * caller's): box.frag finds its pixel centre from gl_FragCoord */
        double x = r->acc_fbo ? 0.0 : (double)r->vx, y = r->acc_fbo ? 0.0 : (double)r->vy;
        double w = r->acc_fbo ? (double)r->acc_w : (double)r->vw;
        double h = r->acc_fbo ? (double)r->acc_h : (double)r->vh;
        r->gl.Uniform4f(bp->u_vp, (GLfloat)(2.0 / w), (GLfloat)(2.0 / h),
                        (GLfloat)(-1.0 - 2.0 * x / w), (GLfloat)(-1.0 - 2.0 * y / h));
        r->gl.Uniform4f(bp->u_cx, r->u_cx[0], r->u_cx[1], r->u_cx[2], r->u_cx[3]);
        r->gl.Uniform4f(bp->u_cy, r->u_cy[0], r->u_cy[1], r->u_cy[2], r->u_cy[3]);
        r->gl.Uniform3f(bp->u_ex, r->u_ex[0], r->u_ex[1], r->u_ex[2]);
        r->gl.Uniform3f(bp->u_ey, r->u_ey[0], r->u_ey[1], r->u_ey[2]);
    }
    if (bp->u_push >= 0)
        r->gl.Uniform1f(bp->u_push, (GLfloat)ldexp(1.0, 1 - (int)r->subpixel_bits));
}

static void attrib_pointers(vdi_gles2 *r, uint64_t first_box)
{
    uintptr_t base = (uintptr_t)(first_box * VDI__VERTICES_PER_BOX * r->stride);
    GLsizei s = (GLsizei)r->stride;
    r->gl.VertexAttribPointer(ATTR_PIX, 2, GL_UNSIGNED_SHORT, GL_FALSE, s, (const void *)base);
    r->gl.VertexAttribPointer(ATTR_DEPTH, 2, GL_UNSIGNED_SHORT, GL_FALSE, s,
                              (const void *)(base + 4));
    r->gl.VertexAttribPointer(ATTR_COL, r->grey ? 2 : 4, GL_UNSIGNED_BYTE, GL_TRUE, s,
                              (const void *)(base + 8));
}

/* The boxes with the bound program, in the current order. */
void vdi__draw_boxes(vdi_gles2 *r)
{
    r->gl.BindBuffer(GL_ARRAY_BUFFER, r->vbo);
    r->gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->ibo);
    r->gl.EnableVertexAttribArray(ATTR_PIX);
    r->gl.EnableVertexAttribArray(ATTR_DEPTH);
    r->gl.EnableVertexAttribArray(ATTR_COL);
    r->st.draw_calls = 0;
    if (r->nindices == 0) {
        /* nothing */
    } else if (r->idx32) {
        attrib_pointers(r, 0);
        r->gl.DrawElements(GL_TRIANGLES, (GLsizei)r->nindices, GL_UNSIGNED_INT, 0);
        r->st.draw_calls = 1;
    } else {
        uint64_t i;
        for (i = 0; i < r->nruns; i++) {
            const vdi__run *run = &r->runs[i];
            attrib_pointers(r, (uint64_t)run->block * r->block_boxes);
            r->gl.DrawElements(GL_TRIANGLES, (GLsizei)run->count, GL_UNSIGNED_SHORT,
                               (const void *)(uintptr_t)(run->first * 2u));
        }
        r->st.draw_calls = (uint32_t)r->nruns;
    }
    r->gl.DisableVertexAttribArray(ATTR_PIX);
    r->gl.DisableVertexAttribArray(ATTR_DEPTH);
    r->gl.DisableVertexAttribArray(ATTR_COL);
}
