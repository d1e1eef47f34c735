// box.frag -- opacity-corrected compositing of one back-face fragment of a
// frustum (paper Alg. 2, Eq. 6), GLSL ES 1.00. Defines as in box.vert.
// The fragment P lies on a back face or, for a box drawn as its silhouette
// hexagon (order.c), on a triangle through its corners, of the box dilated
// by a small margin (box.vert), so that every pixel centre whose ray meets
// the exact box gets a fragment whatever the rasterizer's sub-pixel
// snapping. P is any point of the ray in the dilated box. Going along
// the view ray, X(u) = P + u V (V = E - P for a perspective camera, the
// unit direction towards the viewer for an orthographic one), each exact
// constraint g(X(u)) = g(P) + u g(V) (linear, so interpolated exactly) is
// >= 0 on an interval of u; their intersection, below the near plane, is the
// piece [ulo, uhi] of the ray inside the box, in units of mu / |V| so that
// it is O(1) (see box.vert). Then l / mu = (uhi - ulo) |V| / L and
// kappa = 1 - (1 - alpha)^(l / mu) = 1 - exp2(log2(1 - alpha) l / mu)
// (never pow()); a thin box (mu = 0) composites kappa = alpha.
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
// The walk's loop indices reach 65534 (a list of 65535): highp int holds
// (-2^16, 2^16); the mediump default need not (Mesa: 16-bit, which wrapped
// at 32768).
precision highp int;
#define VDI_EPS 1.0e-30
#define VDI_BIG 1.0e30
#define VDI_TOL 1.0e-5
#define VDI_PAR 1.0e-6
#else
precision mediump float;
#define VDI_EPS 6.1035156e-5
#define VDI_BIG 16384.0
#define VDI_TOL 3.90625e-3
#define VDI_PAR 6.1035156e-5
#endif
// VDI_TOL: box-local units (the box is [0, 1] on each axis), some hundred
// times the interpolation error of a varying of that size (float32, or
// fp16 for mediump). VDI_PAR: |g(V)| below it is a ray parallel to a face
// up to rounding (float32; mediump: the smallest normal fp16, so that only
// a g(V) that is 0 or nearly so counts).

varying vec3 v_plo, v_phi;
varying vec3 v_klo, v_khi;
varying vec4 v_col;
varying vec4 v_aux;
varying vec3 v_pe;
uniform float u_far;     // far / near (perspective), far - near (orthographic)

#if defined(WALK) && !defined(GL_FRAGMENT_PRECISION_HIGH)
#error "the walk path needs highp fragment floats (runtime.c: walk_fits)"
#endif
#ifdef WALK
// The walk path (highp only; docs/runtime-gles2.md "The walk"): the box
// is a brick, a depth range of a tile of VDI_TILE x VDI_TILE lists
// (bricks.h), and the fragment walks its ray through the tile's pixel
// columns front to back, compositing the supersegments of each column
// that reach into the brick, from textures:
//   u_bricks  per brick a block of VDI_TILE^2 texels from v_brk: RGB =
//             index n of the column's first texel in the brick (24 bits),
//             A = count (255: read on to the list's sentinel)
//   u_segdep  per texel: front code (hi, lo bytes), back code (hi, lo);
//             each list is followed by a sentinel texel, front > back
//   u_segcol  per texel: r, g, b, opacity code (GREY: L, L, L, A)
// VDI_MAXLIST (the largest count, or the longest list where a count is
// 255: at most 65535 as R-0213 bounds it, within highp int's range)
// bounds the loop over a column.
// Samplers are highp: their default in a fragment shader is lowp, whose
// results a driver may round to fp16 (Mesa does), and a 16-bit code or a
// 24-bit index needs every bit of the bytes.
uniform highp sampler2D u_bricks;
uniform highp sampler2D u_segdep;
uniform highp sampler2D u_segcol;
uniform vec3 u_texdim;     // texels per row TW (a power of two), 1 / TW, 1 / rows
uniform vec2 u_bdim;       // 1 / the brick texture's width, height
varying vec4 v_brk;        // as in box.vert: the texel of the brick's first
                           // column; its columns, rows (a rectangle of the tile)
uniform mat4 u_geye;       // as in box.vert
uniform vec4 u_grid;       // as in box.vert: 2 VDI_TILE / W, 2 VDI_TILE / H, ...
#define VDI_CELL_TOL 1.0e-5
#define VDI_OPAQUE 0.99975586

// Texel n of the segment textures (exact: n < 2^24, TW a power of two).
vec2 seg_coord(float n)
{
    float y = floor((n + 0.5) * u_texdim.y);
    return vec2((n - y * u_texdim.x + 0.5) * u_texdim.y, (y + 0.5) * u_texdim.z);
}

// The piece [ulo, uhi] of the ray inside the brick (in u' units, u' = uhi
// nearest the eye) crosses the tile's pixel columns in a sequence that a
// 2D DDA finds: the ray's position across the tile, f = L / (L + R) per
// axis (L, R: the constraint values to the tile's left and right edges,
// resp. top and bottom, both linear in u'), is monotone along the ray
// (df/du' has the sign of L1 R0 - L0 R1, a constant), and column
// boundary s = i / VDI_TILE is crossed where (1 - s) L - s R = 0, a linear
// equation. In each column the depth z(u') (box units) is linear too, so a
// supersegment [front, back] covers the u' interval where z is between its
// planes: l / mu of the supersegment (paper Eq. 6) is that length in u'
// times |V| / L (as in the box path) times mu_tile / mu, and kappa =
// 1 - exp2(log2(1 - alpha) l / mu) exactly as for a box. Columns are
// composited front to back into acc; within a column the list is read
// forward (sorted by depth, R-0302), which is front to back along the
// ray when z grows away from the eye, else back to front ("over").
vec4 walk(float ulo, float uhi, vec3 wlo, vec3 whi)
{
    float T = float(VDI_TILE);
    vec4 acc = vec4(0.0);
    if (!(ulo < uhi))
        return acc;
    vec2 tile = floor(v_col.xy + 0.5);   // the brick's first pixel
    vec2 brk = floor(v_brk.xy + 0.5);
    vec2 nc = floor(v_brk.zw + 0.5);
    vec2 L0 = vec2(v_plo.x, v_phi.y), R0 = vec2(v_phi.x, v_plo.y);
    vec2 L1 = vec2(wlo.x, whi.y), R1 = vec2(whi.x, wlo.y);
    // f is monotone, so its ends give the direction in which the cells
    // step as u' decreases: stp (0: the ray keeps its column, moving less
    // than VDI_CELL_TOL; the sign of df/du' itself is rounding for a ray
    // nearly parallel to the column walls). The first cell is the one at
    // uhi (one entered exactly at a boundary and leaving it at once is
    // crossed at zero length below); VDI_CELL_TOL (pixels) gives a ray in
    // a column boundary to the column right of / below it (a pixel owns
    // its left and top lines, as in the box path and cpu.c).
    vec2 Ls = L0 + uhi * L1, Rs = R0 + uhi * R1;
    vec2 Le = L0 + ulo * L1, Re = R0 + ulo * R1;
    vec2 fs = Ls / max(Ls + Rs, VDI_EPS), fe = Le / max(Le + Re, VDI_EPS);
    vec2 stp = sign(fe - fs) * step(VDI_CELL_TOL, abs(fe - fs) * nc);
    vec2 cell = clamp(floor(fs * nc + VDI_CELL_TOL), vec2(0.0), nc - 1.0);
    float z0 = v_plo.z, z1 = wlo.z;            // z(u') = z0 + u' z1
    float zpar = 1.0 - step(VDI_PAR, abs(z1)); // 1: the ray keeps its depth
    float iz = 1.0 / (z1 + zpar);
    float fwd = step(z1, 0.0);                 // 1: the list order is the walk's
#ifdef NEW_ORTHO
    float lenv = 1.0;
#else
    float lenv = length(v_pe);
#endif
    float ucur = uhi;
    for (int k = 0; k < 2 * VDI_TILE; k++) {
        // The boundary ahead on each axis, G = (1 - s) L - s R = (L + R)(f - s),
        // linear in u': its values at both ends of what is left of the
        // piece give the crossing by interpolation (well conditioned: they
        // have opposite signs), or none; a ray already on or past it by
        // rounding (a corner) crosses it here, at zero length.
        vec2 sb = (cell + step(0.5, stp)) / nc;
        vec2 Ga = (1.0 - sb) * (L0 + ucur * L1) - sb * (R0 + ucur * R1);
        vec2 Gb = (1.0 - sb) * Le - sb * Re;
        vec2 past = abs(stp) * step(0.0, Ga * stp);
        vec2 meets = abs(stp) * step(0.0, Gb * stp) * (1.0 - past);
        // (Ga - Gb where the boundary is met: then Ga != 0 and Gb has the
        // other sign or is 0; else exactly 1: Ga - Gb + 1 could round to 0,
        // and 0 * inf is NaN)
        vec2 t = Ga / (meets * (Ga - Gb) + (1.0 - meets));
        vec2 ub = past * ucur + meets * (ucur + (ulo - ucur) * t)
                - (1.0 - past - meets) * VDI_BIG;
        float un = min(max(max(ub.x, ub.y), ulo), ucur);
        vec2 pix = tile + cell;
        vec4 bt = texture2D(u_bricks, (brk + cell + 0.5) * u_bdim);
        float cnt = floor(bt.a * 255.0 + 0.5);
        if (cnt > 0.5) {
            float n = dot(floor(bt.rgb * 255.0 + 0.5), vec3(65536.0, 256.0, 1.0));
            float lim = cnt > 254.5 ? 65536.0 : cnt;
#ifdef GEN_ORTHO
            float icos = length(u_geye[2].xyz);
#else
            vec2 ndc = vec2(-1.0 + (pix.x + 0.5) * u_grid.x / T, 1.0 - (pix.y + 0.5) * u_grid.y / T);
            float icos = length((u_geye * vec4(ndc, 1.0, 0.0)).xyz);
#endif
            float scale = lenv * v_aux.x / icos;   // l / mu = du' scale / (back - front)
            float zc = z0 + ucur * z1, zn = z0 + un * z1;
            float zmax = max(zc, zn) + VDI_TOL;
            vec4 cc = vec4(0.0);
            // the column's supersegments in the brick, in list order; one
            // before the piece composites a zero length (it ends before)
            for (int j = 0; j < VDI_MAXLIST; j++) {
                if (float(j) >= lim)
                    break;
                vec2 tc = seg_coord(n + float(j));
                vec4 dp = texture2D(u_segdep, tc);
                vec2 code = floor(vec2(dot(dp.xy, vec2(65280.0, 255.0)),
                                       dot(dp.zw, vec2(65280.0, 255.0))) + 0.5);
                vec2 zs = (code - v_col.z) * v_col.w;
                if (code.x > code.y || zs.x > zmax)
                    break;
                vec4 c = texture2D(u_segcol, tc);
                // u' interval in the supersegment, within the column's piece
                vec2 uz = (zs - z0) * iz;
                float ua = max(min(uz.x, uz.y), un), ub2 = min(max(uz.x, uz.y), ucur);
                // a ray at constant depth: inside when front <= z < back
                float inpar = step(zs.x, z0) * (1.0 - step(zs.y, z0));
                ua = ua * (1.0 - zpar) + un * zpar;
                ub2 = ub2 * (1.0 - zpar) + (un + (ucur - un) * inpar) * zpar;
                float ca = floor(c.a * 255.0 + 0.5);   // spec 7.2, as box.vert
                float l2 = ca < 0.5 ? 0.0
                         : (ca > 254.5 ? -24.0 : -exp2(-12.0 + (ca - 1.0) * 0.06160064));
                // thin (front == back): alpha where the ray crosses its
                // plane in (un, ucur]; opaque: alpha = 1 where the piece in
                // it has a length (a touch at a column's end is the
                // neighbour's, as in cpu.c)
                float thin = step(code.y, code.x);
                float crosses = thin * (1.0 - zpar) * step(un, uz.x - VDI_EPS) * step(uz.x, ucur)
                              + (1.0 - thin) * mix(1.0 - step(ub2, ua), inpar, zpar);
                float opaque = step(254.5, ca);
                float lmu = min(max(ub2 - ua, 0.0) * scale / max(code.y - code.x, 1.0), 2048.0);
                float e = max(thin, opaque) * crosses + (1.0 - max(thin, opaque)) * lmu;
                float kappa = 1.0 - exp2(l2 * e);
                vec4 sc = vec4(c.rgb, 1.0) * kappa;
                cc = fwd * (cc + (1.0 - cc.a) * sc) + (1.0 - fwd) * (sc + (1.0 - kappa) * cc);
            }
            acc += (1.0 - acc.a) * cc;
        }
        if (un <= ulo || acc.a > VDI_OPAQUE)
            break;
        cell += step(un, ub) * abs(stp) * stp;
        ucur = un;
        if (cell.x < 0.0 || cell.y < 0.0 || cell.x > nc.x - 0.5 || cell.y > nc.y - 0.5)
            break;
    }
    return acc;
}
#endif

void main()
{
    // In u' = u lv (box.vert): g(V) / lv is v_k - v_p / lv (perspective)
    // or v_k (orthographic: V is a direction).
    // The near plane bounds u from above, the far plane from below: the
    // eye-space depth along the ray is -pe.z (1 - u) (perspective) or
    // -pe.z - u (orthographic), in world units before the lv scaling.
#ifdef NEW_ORTHO
    vec3 vlo = v_klo;
    vec3 vhi = v_khi;
    float umax = min(v_aux.z * v_aux.w, VDI_BIG);
    float umin = max((v_aux.z - u_far) * v_aux.w, -VDI_BIG);
#else
    vec3 vlo = v_klo - v_plo * v_aux.y;
    vec3 vhi = v_khi - v_phi * v_aux.y;
    float umax = min((1.0 - v_aux.z / max(-v_pe.z, VDI_EPS)) * v_aux.w, VDI_BIG);
    float umin = max((1.0 - min(v_aux.z * u_far / max(-v_pe.z, VDI_EPS), VDI_BIG)) * v_aux.w,
                     -VDI_BIG);
#endif
    // Slab test of the exact box: g(u) = g(P) + u g(V) >= 0 holds for
    // u <= r = g(P) / -g(V) when g(V) < 0 (an upper bound) and for
    // u >= -r = -g(P) / g(V) when g(V) >= 0 (a lower bound; g(V) = 0 gives
    // -g(P) / eps: no bound when g(P) >= 0, an empty piece otherwise).
    // The bound that does not apply is pushed to -+VDI_BIG by adding
    // 0 or VDI_BIG (exact: never mix() with VDI_BIG, whose x + (y - x) a
    // form cancels to 0).
    // A ray lying in a face plane (|g(V)| < VDI_PAR and |g(P)| < VDI_TOL)
    // is in a face that neighbouring boxes share, and each interpolates
    // its own g(P) ~ 0: its rounding must not decide (holes, or the ray
    // drawn twice). Faces are half-open as in the CPU reference (cpu.c):
    // x0, y1 (a pixel owns its left and top line) and the front are
    // closed, inside; x1, y0 and the back are open, outside. Such a
    // constraint becomes g(V) = 0 with g(P) = +-1: no bound, or empty.
#ifdef WALK
    vec3 wlo = vlo, whi = vhi;         // g(V) / lv before the face rules
#endif
    vec3 clo = vec3(1.0, 0.0, 1.0);   // which of v_plo are closed
    vec3 slo = (1.0 - step(VDI_PAR, abs(vlo))) * (1.0 - step(VDI_TOL, abs(v_plo)));
    vec3 shi = (1.0 - step(VDI_PAR, abs(vhi))) * (1.0 - step(VDI_TOL, abs(v_phi)));
    vec3 plo = (1.0 - slo) * v_plo + slo * (2.0 * clo - 1.0);
    vec3 phi = (1.0 - shi) * v_phi + shi * (1.0 - 2.0 * clo);
    vlo *= 1.0 - slo;
    vhi *= 1.0 - shi;
    vec3 rlo = plo / max(abs(vlo), VDI_EPS);
    vec3 rhi = phi / max(abs(vhi), VDI_EPS);
    vec3 nlo = 1.0 - step(0.0, vlo);   // 1 where g(V) < 0
    vec3 nhi = 1.0 - step(0.0, vhi);
    vec3 hi3 = min(rlo + VDI_BIG * (1.0 - nlo), rhi + VDI_BIG * (1.0 - nhi));
    vec3 lo3 = max(-rlo - VDI_BIG * nlo, -rhi - VDI_BIG * nhi);
    float uhi = min(min(min(hi3.x, hi3.y), hi3.z), umax);
    // No lower bound at P: a fragment of a silhouette triangle (order.c)
    // lies inside the box, and the ray's piece beyond it (u < 0) counts.
    // Some pair of constraints always bounds u from below (V != 0).
    float ulo = max(max(max(lo3.x, lo3.y), lo3.z), umin);
#ifdef WALK
    gl_FragColor = walk(ulo, uhi, wlo, whi);
#else
    // l / mu, capped at 2048: with alpha >= 1/255 the exponent is then
    // below -11.6 (kappa within 3.2e-4 of its true value) and stays in
    // the fp16 range.
#ifdef NEW_ORTHO
    float lmu = min(max(uhi - ulo, 0.0), 2048.0);
#else
    float lmu = min(max(uhi - ulo, 0.0) * length(v_pe), 2048.0);
#endif
    // A thin or opaque box composites alpha wherever the ray crosses it
    // (a step in l, decided by the exact slab test above, not by the
    // rasterizer's snapped edges: the geometry is dilated for that).
    float crosses = step(ulo, uhi);
    float kappa = 1.0 - exp2(v_aux.x * crosses + v_col.a * lmu);
    gl_FragColor = vec4(v_col.rgb * kappa, kappa);
#endif
}
