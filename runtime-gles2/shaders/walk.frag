// walk.frag -- the walk path (GLSL ES 1.00, highp only; docs/runtime-
// gles2.md "The walk"): each fragment walks its own view ray through the
// pixel columns of the generating camera, front to back, and composites
// the supersegments that the ray meets with their opacity corrected for
// the length l of its piece in each (paper Eq. 6). The columns are the
// frustums of the lists: the ray's piece in a column is a supersegment
// frustum's piece when cut by the supersegment's front and back planes, so
// this composites exactly what the box path's frustums do, in ray order,
// with no geometry and no per-view ordering.
// The runtime prepends "#version 100" and defines GEN_ORTHO (the
// generating camera is orthographic), NEW_ORTHO (the new one is), VDI_TILE (lists per tile side,
// slabs.h), VDI_MAXCELLS (the most columns a ray can cross) and
// VDI_MAXLIST (the longest list): constant loop bounds (Appendix A).
#ifndef GL_FRAGMENT_PRECISION_HIGH
#error "the walk path needs highp fragment floats (runtime.c: walk_fits)"
#endif
precision highp float;
precision highp int;
// Samplers are highp: their default in a fragment shader is lowp, whose
// results a driver may round to fp16 (Mesa does), and a 16-bit code or a
// 24-bit index needs every bit of the bytes.
//   u_tiles   per tile two texels: its first slab entry (RGB, 24 bits) and
//             log2 K + 1 (A; 0: an empty tile); zlo (RG) and zr (BA)
//   u_slabs   per slab and column: the texel of its first supersegment to
//             read (RGB, 24 bits; slabs.h) and a lower bound of that
//             supersegment's front (A, in 1/255 of the tile's range; 255:
//             none)
//   u_segdep  per texel: front code (hi, lo bytes), back code (hi, lo);
//             each list is followed by a sentinel texel, front > back
//   u_segcol  per texel: r, g, b, opacity code (grey layout: L, L, L, A)
uniform highp sampler2D u_tiles;
uniform highp sampler2D u_slabs;
uniform highp sampler2D u_segdep;
uniform highp sampler2D u_segcol;
uniform vec3 u_texdim;    // supersegment textures: TW (a power of two), 1 / TW, 1 / rows
uniform vec3 u_slabdim;   // slab entry texture: the same
uniform vec2 u_tiledim;   // tile texture: 1 / its width, 1 / its height
uniform vec4 u_grid;      // W, H of the generating image, depth of code 0, depth per code
uniform vec4 u_bbox;      // the columns of the non-empty lists: first x, y, last x, y + 1
uniform vec2 u_zrange;    // the smallest front and largest back code of the VDI
uniform mat4 u_eyeq;      // eye space of the new camera -> Q
uniform mat4 u_geye;      // Q -> eye space of the generating camera
uniform float u_tfar;     // the ray parameter at the far plane (0 at the near one)
varying vec4 v_en;

#define VDI_BIG 1.0e30
#define VDI_EPS 1.0e-30
#define VDI_CELL_TOL 1.0e-5
#define VDI_OPAQUE 0.99975586

// Texel n of a texture of TW texels per row (exact: n < 2^24).
vec2 texel(float n, vec3 dim)
{
    float y = floor((n + 0.5) * dim.y);
    return vec2((n - y * dim.x + 0.5) * dim.y, (y + 0.5) * dim.z);
}

float bytes24(vec3 c)
{
    return dot(floor(c * 255.0 + 0.5), vec3(65536.0, 256.0, 1.0));
}

// Where the ray, in [tcur, thi], crosses boundary bnd of each axis that
// it steps along (stp): h(t) = stp (bnd w(t) - A(t)), linear in t, is > 0
// while the ray is before it. Its values at tcur and thi give the crossing
// by interpolation (well conditioned: they have opposite signs), or none
// (VDI_BIG); a ray already on or past it by rounding (a corner) crosses it
// at tcur. (ha - hb where the boundary is met: then ha > 0 >= hb; else
// exactly 1, so that no 0 / 0 or 0 * inf arises.)
vec2 crossing(vec2 bnd, float tcur, float thi, vec2 stp, vec2 A0, vec2 A1, float w0, float w1)
{
    vec2 ha = stp * (bnd * (w0 + tcur * w1) - (A0 + tcur * A1));
    vec2 hb = stp * (bnd * (w0 + thi * w1) - (A0 + thi * A1));
    vec2 past = abs(stp) * (1.0 - step(VDI_EPS, ha));
    vec2 meets = abs(stp) * (1.0 - step(VDI_EPS, hb)) * (1.0 - past);
    return past * tcur + meets * (tcur + (thi - tcur) * ha / (meets * (ha - hb) + (1.0 - meets)))
         + (1.0 - past - meets) * VDI_BIG;
}

// The constraint g0 + t g1 >= 0 cuts [lo, hi] (one side of a slab test).
vec2 cut(vec2 r, float g0, float g1)
{
    if (g1 > 0.0)
        r.x = max(r.x, -g0 / g1);
    else if (g1 < 0.0)
        r.y = min(r.y, -g0 / g1);
    else if (g0 < 0.0)
        r.y = -VDI_BIG;
    return r;
}

void main()
{
    // The ray: Q(t) = qn + t dq from the near-plane point n (t = 0) to the
    // far plane (t = u_tfar). In the new camera's eye space the direction
    // is n itself (perspective: the ray from the eye through n; t up to
    // far / near - 1) or -z (orthographic; t up to far - near). Neither is
    // a difference of two points far apart (a far-plane point from the
    // inverse projection, w -> near / far, would lose the direction to
    // float rounding), and t starts at 0 (near / far = 0.999999 leaves
    // t in [0, 1e-6], not [1, 1.000001]).
    vec3 en = v_en.xyz / v_en.w;
    vec4 qn = u_eyeq * vec4(en, 1.0);
#ifdef NEW_ORTHO
    vec4 dq = u_eyeq * vec4(0.0, 0.0, -1.0, 0.0);
    float lray = 1.0;                // world length per unit t
#else
    vec4 dq = u_eyeq * vec4(en, 0.0);
    float lray = length(en);
#endif
    float W = u_grid.x, H = u_grid.y;
#ifdef GEN_ORTHO
    float w0 = 1.0, w1 = 0.0;
#else
    float w0 = qn.z, w1 = dq.z;
#endif
    // Pixel coordinates in the generating image: (A0 + t A1) / (w0 + t w1),
    // pixel (0, 0) at the top left (x_c = -w, y_c = w).
    vec2 A0 = vec2(qn.x + w0, w0 - qn.y) * vec2(0.5 * W, 0.5 * H);
    vec2 A1 = vec2(dq.x + w1, w1 - dq.y) * vec2(0.5 * W, 0.5 * H);
    // Depth code along the ray: z(t) = z0 + t z1.
    float z0 = (qn.z - u_grid.z) / u_grid.w, z1 = dq.z / u_grid.w;
    // The ray's piece [tlo, thi] inside the columns of the non-empty lists
    // and within a code of the VDI's depth range (slab test; w > 0 there).
    vec2 r = vec2(0.0, u_tfar);
    r = cut(r, A0.x - u_bbox.x * w0, A1.x - u_bbox.x * w1);
    r = cut(r, u_bbox.z * w0 - A0.x, u_bbox.z * w1 - A1.x);
    r = cut(r, A0.y - u_bbox.y * w0, A1.y - u_bbox.y * w1);
    r = cut(r, u_bbox.w * w0 - A0.y, u_bbox.w * w1 - A1.y);
    r = cut(r, z0 - (u_zrange.x - 1.0), z1);
    r = cut(r, (u_zrange.y + 1.0) - z0, -z1);
    vec4 acc = vec4(0.0);
    if (!(r.x < r.y)) {
        gl_FragColor = acc;
        return;
    }
    // From here t is measured from the piece's entry: the values along the
    // ray (pixel position, depth code) are then small differences of
    // nearby numbers, not of the near plane's, far from the data (float
    // keeps a supersegment's length to its own precision, not to that of
    // the whole near-far range).
    A0 += r.x * A1;
    w0 += r.x * w1;
    z0 += r.x * z1;
    float tlo = 0.0, thi = r.y - r.x;
    // The columns crossed, in order (a 2D DDA): the pixel position is
    // monotone along the ray, and boundary column s is met where
    // A(t) - s w(t) = 0, a linear equation in t.
    vec2 ps = (A0 + tlo * A1) / (w0 + tlo * w1);
    vec2 pe = (A0 + thi * A1) / (w0 + thi * w1);
    // stp: the direction the cells step in (0: the ray keeps its column,
    // moving less than VDI_CELL_TOL pixels); a ray starting on a boundary
    // is in the cell it enters, and one that keeps to a boundary in the
    // cell right of / below it (a pixel owns its left and top lines, as in
    // cpu.c).
    vec2 stp = sign(pe - ps) * step(VDI_CELL_TOL, abs(pe - ps));
    vec2 cell = clamp(floor(ps + (stp + (1.0 - abs(stp))) * VDI_CELL_TOL),
                      vec2(0.0), vec2(W, H) - 1.0);
    float zpar = 1.0 - step(1.0e-4, abs(z1 * (thi - tlo)));   // 1: constant depth
    float iz = 1.0 / (z1 + zpar);
    float zmid = z0 + 0.5 * (tlo + thi) * z1;
    float fwd = step(0.0, z1);     // 1: the lists' order is the ray's
    float T = float(VDI_TILE);
    float tcur = tlo;
#ifdef COUNT_CELLS
    float visits = 0.0;
#endif
    for (int k = 0; k < VDI_MAXCELLS; k++) {
        // The cell's tile (slabs.h) and where the ray leaves it (te: per
        // axis, tx: first). A tile that is empty, or whose depth range
        // the ray's piece in it misses, is crossed in one step, to the cell
        // where the ray enters the next tile: on the axis it leaves by, the
        // next tile's edge cell; on the other, the cell it is in there.
        vec2 tile = floor(cell / T);
        vec4 ta = texture2D(u_tiles, vec2(2.0 * tile.x + 0.5, tile.y + 0.5) * u_tiledim);
        vec4 tz = floor(texture2D(u_tiles, vec2(2.0 * tile.x + 1.5, tile.y + 0.5) * u_tiledim)
                        * 255.0 + 0.5);
        float logk = floor(ta.a * 255.0 + 0.5);
        float zlo = tz.r * 256.0 + tz.g, zr = tz.b * 256.0 + tz.a + 1.0;   // R = zr + 1
        vec2 te = crossing(tile * T + step(0.5, stp) * T, tcur, thi, stp, A0, A1, w0, w1);
        float tx = min(min(te.x, te.y), thi);
        float zt0 = z0 + tcur * z1, zt1 = z0 + tx * z1;
        if (logk < 0.5 || max(zt0, zt1) < zlo - 1.0 || min(zt0, zt1) > zlo + zr) {
            if (tx >= thi)
                break;
            vec2 m = step(te, vec2(tx));
            vec2 p = (A0 + tx * A1) / (w0 + tx * w1);
            vec2 inside = clamp(floor(p), tile * T, tile * T + T - 1.0);
            cell = m * (tile * T + step(0.5, stp) * (T + 1.0) - 1.0) + (1.0 - m) * inside;
            tcur = tx;
            if (cell.x < 0.0 || cell.y < 0.0 || cell.x > W - 0.5 || cell.y > H - 0.5)
                break;
            continue;
        }
        // The cell's piece [tcur, tn] of the ray: its depth codes, the
        // slab of the nearest, and the slab entry (slabs.h): the texel of
        // the first supersegment to read and a lower bound of its front
        // (A, in 1/255 of the tile's range; 255: none).
        vec2 tb = crossing(cell + step(0.5, stp), tcur, thi, stp, A0, A1, w0, w1);
        float tn = min(min(tb.x, tb.y), thi);
        float za = z0 + tcur * z1, zb = z0 + tn * z1;
        float zmin = min(za, zb), zmax = max(za, zb) + 1.0 / 64.0;
        float kk = exp2(logk - 1.0);
        float slab = clamp(floor((zmin - zlo) * kk / zr), 0.0, kk - 1.0);
        vec2 lc = cell - tile * T;
        vec4 ent = texture2D(u_slabs, texel(bytes24(ta.rgb) + (slab * T + lc.y) * T + lc.x,
                                            u_slabdim));
        float n = bytes24(ent.rgb);
        float flb = zlo + floor(ent.a * 255.0 + 0.5) * zr / 255.0;
        if (tn > tcur && flb <= zmax) {
#ifdef COUNT_CELLS
            visits += 1.0;
#endif
#ifdef GEN_ORTHO
            float icos = length(u_geye[2].xyz);
#else
            vec2 ndc = vec2((cell.x + 0.5) * 2.0 / W - 1.0, 1.0 - (cell.y + 0.5) * 2.0 / H);
            float icos = length((u_geye * vec4(ndc, 1.0, 0.0)).xyz);
#endif
            // Eq. 6: mu = (back - front) (depth per code) icos, the length
            // of the generating pixel-centre ray between the planes; so
            // l / mu = dt lray / ((back - front) scale')
            float scale = lray / (icos * u_grid.w);
            vec4 cc = vec4(0.0);
            // the column's supersegments from the entry, in list order,
            // until one starts beyond the piece (or the sentinel)
            for (int j = 0; j < VDI_MAXLIST; j++) {
                vec2 tc = texel(n + float(j), u_texdim);
                vec4 dp = texture2D(u_segdep, tc);
                vec2 code = floor(vec2(dot(dp.xy, vec2(65280.0, 255.0)),
                                       dot(dp.zw, vec2(65280.0, 255.0))) + 0.5);
                if (code.x > code.y || code.x > zmax)
                    break;
                vec4 c = texture2D(u_segcol, tc);
                // the t interval of the supersegment, within the piece
                vec2 uz = (code - z0) * iz;
                float ua = max(min(uz.x, uz.y), tcur), ub = min(max(uz.x, uz.y), tn);
                // a ray at constant depth: inside when front <= z < back
                float inpar = step(code.x, zmid) * (1.0 - step(code.y, zmid));
                float ca = floor(c.a * 255.0 + 0.5);   // spec 7.2, as box.vert
                float l2 = ca < 0.5 ? 0.0
                         : (ca > 254.5 ? -24.0 : -exp2(-12.0 + (ca - 1.0) * 0.06160064));
                // thin (front == back): alpha where the ray crosses its
                // plane in [tcur, tn); opaque: alpha where the piece in it
                // has a length; else kappa = 1 - exp2(log2(1 - alpha) l / mu)
                // (never pow), l / mu capped at 2048 as in box.frag
                float thin = step(code.y, code.x);
                float crosses = thin * (1.0 - zpar) * step(tcur, uz.x) * (1.0 - step(tn, uz.x))
                              + (1.0 - thin) * mix(1.0 - step(ub, ua), inpar, zpar);
                float opaque = step(254.5, ca);
                float len = mix(max(ub - ua, 0.0), (tn - tcur) * inpar, zpar);
                float lmu = min(len * scale / max(code.y - code.x, 1.0), 2048.0);
                float e = max(thin, opaque) * crosses + (1.0 - max(thin, opaque)) * lmu;
                float kappa = 1.0 - exp2(l2 * e);
                vec4 sc = vec4(c.rgb, 1.0) * kappa;
                // front to back along the ray: "under" where the list's
                // order is the ray's, else "over"
                cc = fwd * (cc + (1.0 - cc.a) * sc) + (1.0 - fwd) * (sc + (1.0 - kappa) * cc);
            }
            acc += (1.0 - acc.a) * cc;
        }
        if (tn >= thi || acc.a > VDI_OPAQUE)
            break;
        cell += step(tb, vec2(tn)) * stp;
        tcur = tn;
        if (cell.x < 0.0 || cell.y < 0.0 || cell.x > W - 0.5 || cell.y > H - 0.5)
            break;
    }
#ifdef COUNT_CELLS
    gl_FragColor = vec4(visits);
#else
    gl_FragColor = acc;
#endif
}
