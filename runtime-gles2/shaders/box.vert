// box.vert -- one corner of a supersegment's frustum, GLSL ES 1.00.
// The runtime prepends "#version 100" and the variant defines:
//   GEN_ORTHO  the generating camera is orthographic (else perspective)
//   NEW_ORTHO  the new camera is orthographic (else perspective)
//   GREY       L+A layout: a_col is (L, A) and r = g = b = L
// Q is the box-column space of the generating camera: Q = (x_c, y_c, d, h)
// with x_c, y_c its clip coordinates, d the planar eye depth and h the
// homogeneous coordinate of the world point (1 for points, 0 for
// directions). Every box constraint (x0 w <= x_c <= x1 w, y0 w <= y_c <=
// y1 w, front h <= d <= back h; w = d in perspective, h in ortho) is linear
// in Q, hence in world space, so interpolated varyings stay exact.
attribute vec2 a_pix;    // cell x + 32768 cx, cell y + 32768 cy
attribute vec2 a_depth;  // depth code of this corner, code of the other face
attribute vec4 a_col;    // r, g, b, a as normalized bytes (GREY: L, a)

uniform mat4 u_clip;     // Q -> clip space of the new camera
uniform mat4 u_eye;      // Q -> eye space of the new camera
uniform mat4 u_geye;     // Q -> eye space of the generating camera
uniform vec4 u_k;        // Q of the new eye (a point), or of the direction
                         // towards the viewer (orthographic new camera)
uniform vec4 u_grid;     // 2/W, 2/H, depth of code 0, depth per code (spec 6)
uniform float u_near;    // near-plane depth of the new camera
#ifdef GL_FRAGMENT_PRECISION_HIGH
uniform vec4 u_vp;       // window -> NDC (box.frag): u_vp.xy is NDC per pixel
uniform float u_push;    // pixels: 2^(1 - GL_SUBPIXEL_BITS), 4 times the snapping
#endif

// Box-local constraint values, each divided by the box's own extent so
// that they lie in [0, 1] at the fragment (P) and are O(distance in box
// sizes) at the eye (K): bounded magnitudes for mediump.
varying vec3 v_plo, v_phi;   // at the corner: x - x0, y - y0, d - front; x1 - x, ...
varying vec3 v_klo, v_khi;   // the same at the eye point / eye direction, / lv
varying vec4 v_col;          // colour, log2(1 - alpha) of a thick box (else 0)
varying vec4 v_aux;          // log2(1 - alpha) of a thin or opaque box (else 0),
                             // 1 / lv, near / L (ortho: depth - near), lv;
                             // lv = L / mu (ortho: 1 / mu)
varying vec3 v_pe;           // eye-space position / L (perspective new camera)
// The box and the corner's clip position, for box.frag's move of P onto
// its pixel's ray (the rasterizer interpolates at snapped corners).
varying vec4 v_clip;         // clip x, y, w of the corner; x0 of the box
varying float v_y1, v_front, v_back, v_ilbox;  // y1, front, back; 1 / L (0: ortho)

#define VDI_MARGIN (1.0 / 64.0)

void main()
{
    vec2 hi = step(32768.0, a_pix);
    vec2 cell = a_pix - 32768.0 * hi;
    float cf = min(a_depth.x, a_depth.y);
    float cb = max(a_depth.x, a_depth.y);
    float df = u_grid.z + cf * u_grid.w;
    float db = u_grid.z + cb * u_grid.w;
    float dz = u_grid.z + a_depth.x * u_grid.w;
    float x0 = -1.0 + cell.x * u_grid.x;
    float x1 = x0 + u_grid.x;
    float y1 = 1.0 - cell.y * u_grid.y;
    float y0 = y1 - u_grid.y;
    vec2 ext = vec2(x1 - x0, y1 - y0);
    // The corner of the box dilated by VDI_MARGIN of its extent on every
    // axis: the rasterized faces then cover the exact box with a margin of
    // a few hundredths of its projected size, more than any sub-pixel
    // snapping; the constraints below stay those of the exact box.
    vec2 c = vec2(mix(x0 - VDI_MARGIN * ext.x, x1 + VDI_MARGIN * ext.x, hi.x),
                  mix(y1 + VDI_MARGIN * ext.y, y0 - VDI_MARGIN * ext.y, hi.y));
    float dm = VDI_MARGIN * max(db - df, u_grid.w);
    dz += (a_depth.x > a_depth.y ? dm : (a_depth.x < a_depth.y ? -dm : 0.0));
#ifdef GEN_ORTHO
    vec4 q = vec4(c, dz, 1.0);
    float wq = q.w;
    float wk = u_k.w;
    vec2 kxy = ext;
    vec4 dq = vec4(0.0, 0.0, 1.0, 0.0);
#else
    vec4 q = vec4(c * dz, dz, 1.0);
    float wq = q.z;
    float wk = u_k.z;
    vec2 kxy = ext * db;
    vec4 dq = vec4(x0 + 0.5 * ext.x, y0 + 0.5 * ext.y, 1.0, 0.0);
#endif
    // A thin box (front == back codes) has both depth constraints 0 at its
    // face; one code of extent keeps the division finite.
    vec3 kinv = 1.0 / vec3(kxy, max(db - df, u_grid.w));
    v_plo = vec3(q.x - x0 * wq, q.y - y0 * wq, q.z - df * q.w) * kinv;
    v_phi = vec3(x1 * wq - q.x, y1 * wq - q.y, db * q.w - q.z) * kinv;
    vec3 klo = vec3(u_k.x - x0 * wk, u_k.y - y0 * wk, u_k.z - df * u_k.w) * kinv;
    vec3 khi = vec3(x1 * wk - u_k.x, y1 * wk - u_k.y, db * u_k.w - u_k.z) * kinv;
    gl_Position = u_clip * q;
    v_clip = vec4(gl_Position.xyw, x0);
#ifdef GL_FRAGMENT_PRECISION_HIGH
    // The rasterizer snaps the corners to its sub-pixel grid (up to half a
    // step, 1/32 pixel at the 4 bits ES 2.0 allows), which can uncover a
    // pixel centre that the dilated box covers by less: the corner is
    // pushed out along each of its three edges, by u_push pixels along
    // each edge's direction in the window (away from the corner at its
    // other end). A silhouette edge then moves out by at least u_push
    // times the largest cosine between its normal and the other two
    // edges at its ends (each such term is >= 0: the corner is extreme
    // along the normal), which a sliver seen edge-on keeps near 1; a push
    // away from the box centre's projection moved such an edge by the
    // cosine of a nearly right angle and needed 16 times the snapping
    // (docs/runtime-gles2.md). Edges shorter than 1/4096 pixel (a thin
    // box's depth) give no direction.
    // The varyings stay those of q: box.frag finds P on its pixel's ray
    // from v_clip, wherever the rasterizer put the fragment.
    if (gl_Position.w > 0.0) {
        vec2 win = gl_Position.xy / gl_Position.w / u_vp.xy, push = vec2(0.0);
        vec2 ox = vec2(mix(x1 + VDI_MARGIN * ext.x, x0 - VDI_MARGIN * ext.x, hi.x), c.y);
        vec2 oy = vec2(c.x, mix(y0 - VDI_MARGIN * ext.y, y1 + VDI_MARGIN * ext.y, hi.y));
        float oz = u_grid.z + a_depth.y * u_grid.w +
                   (a_depth.y > a_depth.x ? dm : (a_depth.y < a_depth.x ? -dm : 0.0));
  #ifdef GEN_ORTHO
        vec4 e0 = u_clip * vec4(ox, dz, 1.0);
        vec4 e1 = u_clip * vec4(oy, dz, 1.0);
        vec4 e2 = u_clip * vec4(c, oz, 1.0);
  #else
        vec4 e0 = u_clip * vec4(ox * dz, dz, 1.0);
        vec4 e1 = u_clip * vec4(oy * dz, dz, 1.0);
        vec4 e2 = u_clip * vec4(c * oz, oz, 1.0);
  #endif
        vec2 d0 = win - e0.xy / max(e0.w, 1.0e-30) / u_vp.xy;
        vec2 d1 = win - e1.xy / max(e1.w, 1.0e-30) / u_vp.xy;
        vec2 d2 = win - e2.xy / max(e2.w, 1.0e-30) / u_vp.xy;
        float l0 = length(d0), l1 = length(d1), l2 = length(d2);
        if (e0.w > 0.0 && l0 > 1.0 / 4096.0)
            push += d0 / l0;
        if (e1.w > 0.0 && l1 > 1.0 / 4096.0)
            push += d1 / l1;
        if (e2.w > 0.0 && l2 > 1.0 / 4096.0)
            push += d2 / l2;
        gl_Position.xy += push * u_push * u_vp.xy * gl_Position.w;
    }
  #ifdef VDI_SNAP
    // Tests (vdi_gles2_options.snap_bits): the corner on the grid of
    // 1 / VDI_SNAP pixel, where a rasterizer with that many sub-pixel
    // steps would put it (Mesa's finer grid then leaves it there).
    if (gl_Position.w > 0.0) {
        vec2 win = (gl_Position.xy / gl_Position.w - u_vp.zw) / u_vp.xy;
        win = floor(win * VDI_SNAP + 0.5) / VDI_SNAP;
        gl_Position.xy = (win * u_vp.xy + u_vp.zw) * gl_Position.w;
    }
  #endif
#endif
    v_y1 = y1;
    v_front = df;
    v_back = db;
    vec3 pe = (u_eye * q).xyz;
    // Eq. 6: mu = length of the generating pixel-centre ray between the
    // front and back planes = (back - front) / cos(theta).
    // (one code at least: the scale below stays finite for thin boxes,
    // whose kappa does not depend on l)
    float icos = length((u_geye * dq).xyz);
    float mu = max(cb - cf, 1.0) * u_grid.w * icos;
#ifdef NEW_ORTHO
    // V is the unit direction towards the viewer: l = u (world units).
    v_pe = vec3(0.0);
    v_ilbox = 0.0;
    float lv = 1.0 / mu;
    float az = -pe.z - u_near;   // distance to the near plane (linear in world)
#else
    // V = E - P: |V| per fragment from the eye-space position, which is
    // linear in world space (exact when interpolated, unlike |V| itself
    // when the eye is close to the box). It is scaled by the distance L to
    // the box centre, a per-box constant, to stay O(1) for mediump.
    float xm = 0.5 * (x0 + x1), ym = 0.5 * (y0 + y1), dmid = 0.5 * (df + db);
  #ifdef GEN_ORTHO
    vec4 qc = vec4(xm, ym, dmid, 1.0);
  #else
    vec4 qc = vec4(xm * dmid, ym * dmid, dmid, 1.0);
  #endif
    float lbox = max(length((u_eye * qc).xyz), 1.0e-30);
    v_pe = pe / lbox;
    v_ilbox = 1.0 / lbox;
    float lv = lbox / mu;
    float az = u_near / lbox;
#endif
    // The ray parameter is measured in units of mu / |V| (u' = u lv): the
    // piece of the ray inside this box is then O(1) long, l / mu = u' |V|/L
    // (ortho: u'), and the eye's constraint values are divided by the same
    // lv, so that no fragment quantity depends on the box's distance: a
    // mediump fragment loses only relative precision (test_gles2_f16).
    v_klo = klo / lv;
    v_khi = khi / lv;
#ifndef GL_FRAGMENT_PRECISION_HIGH
    v_klo = clamp(v_klo, -16384.0, 16384.0);
    v_khi = clamp(v_khi, -16384.0, 16384.0);
#endif
#ifdef GREY
    vec3 rgb = vec3(a_col.x);
    float alpha = a_col.y;
#else
    vec3 rgb = a_col.xyz;
    float alpha = a_col.w;
#endif
    // log2(1 - alpha) = -lambda of the opacity code c (spec 7.2): 0 for
    // c = 0, -2^(-12 + (c - 1) s) for c = 1..254 (s = (12 + log2 12) / 253),
    // and -24 for c = 255, alpha = 1 (exp2(-24) < 2^-9 of one 8-bit step:
    // an opaque box stays opaque).
    float ca = floor(alpha * 255.0 + 0.5);
    float l2 = ca < 0.5 ? 0.0
             : (ca > 254.5 ? -24.0 : -exp2(-12.0 + (ca - 1.0) * 0.06160064));
    // kappa = alpha wherever the ray crosses the box for a thin box (mu = 0,
    // the stable limit) and for an opaque one (alpha = 1: kappa = 1 for any
    // l > 0, which no finite exponent would give at a grazing corner).
    float thin = max(step(cb, cf), step(1.0, alpha));
    v_col = vec4(rgb, (1.0 - thin) * l2);
    float head = thin * l2;
    // 1 / lv scales the fragment's own constraint values into u' units;
    // lv scales the near-plane bound. lv = L / mu is large for a box cut by
    // a near plane far from the eye (near / far = 1 - 1e-6: 2e6), so it is
    // capped (fp16 range) only where the fragment shader has no highp: a
    // mediump-only device loses the near-plane cut of such boxes.
#ifdef GL_FRAGMENT_PRECISION_HIGH
    v_aux = vec4(head, 1.0 / lv, az, lv);
#else
    v_aux = vec4(head, 1.0 / lv, az, min(lv, 60000.0));
#endif
}
