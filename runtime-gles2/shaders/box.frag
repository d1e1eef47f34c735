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
#ifdef GL_FRAGMENT_PRECISION_HIGH
// (highp only: a uniform shared with box.vert must have its precision, and
// a mediump gl_FragCoord cannot place a pixel centre to 1/32 pixel)
varying vec4 v_clip;
varying float v_y1, v_front, v_back, v_ilbox;
uniform vec4 u_grid;     // as in box.vert
uniform vec4 u_vp;       // window -> NDC: x = gl_FragCoord.x u_vp.x + u_vp.z, y likewise
uniform vec4 u_cx, u_cy; // Q per unit of clip x, y at fixed clip z and w
uniform vec3 u_ex, u_ey; // new eye-space position per unit of clip x, y
#endif


void main()
{
    // The rasterizer interpolates the varyings with the barycentrics of its
    // snapped corners (GLES2 3.5.1: GL_SUBPIXEL_BITS, as few as 4), so
    // they are those of a point P' up to 2^-(bits+1) pixel off this
    // fragment's pixel centre, and P' + u V' is another ray than the
    // pixel's: near a box's edge the slab test then decides for a ray the
    // reference does not cast (SwiftShader: 4 bits, whole layers wrong in
    // isolated pixels). P is moved onto the pixel's ray at the same clip w
    // (gl_FragCoord: the pixel centre): every varying below is linear in Q,
    // so each changes by its gradient times the move (docs/runtime-gles2.md).
    vec3 plo0 = v_plo, phi0 = v_phi, pe = v_pe;
    float az = v_aux.z;
#ifdef GL_FRAGMENT_PRECISION_HIGH
    {
        vec2 dc = (gl_FragCoord.xy * u_vp.xy + u_vp.zw) * v_clip.z - v_clip.xy;
        vec4 dq = u_cx * dc.x + u_cy * dc.y;
        float x0 = v_clip.w, y0 = v_y1 - u_grid.y;
  #ifdef GEN_ORTHO
        float dw = dq.w;
        vec2 kxy = u_grid.xy;
  #else
        float dw = dq.z;
        vec2 kxy = u_grid.xy * v_back;
  #endif
        vec3 kinv = 1.0 / vec3(kxy, max(v_back - v_front, u_grid.w));
        vec3 dlo = vec3(dq.x - x0 * dw, dq.y - y0 * dw, dq.z - v_front * dq.w) * kinv;
        plo0 += dlo;
        phi0 += vec3(u_grid.x * dw, u_grid.y * dw, (v_back - v_front) * dq.w) * kinv - dlo;
        vec3 de = u_ex * dc.x + u_ey * dc.y;
  #ifdef NEW_ORTHO
        az -= de.z;
  #else
        pe += de * v_ilbox;
  #endif
    }
#endif
    // In u' = u lv (box.vert): g(V) / lv is v_k - v_p / lv (perspective)
    // or v_k (orthographic: V is a direction).
    // The near plane bounds u from above, the far plane from below: the
    // eye-space depth along the ray is -pe.z (1 - u) (perspective) or
    // -pe.z - u (orthographic), in world units before the lv scaling.
#ifdef NEW_ORTHO
    vec3 vlo = v_klo;
    vec3 vhi = v_khi;
    float umax = min(az * v_aux.w, VDI_BIG);
    float umin = max((az - u_far) * v_aux.w, -VDI_BIG);
#else
    vec3 vlo = v_klo - plo0 * v_aux.y;
    vec3 vhi = v_khi - phi0 * v_aux.y;
    float umax = min((1.0 - az / max(-pe.z, VDI_EPS)) * v_aux.w, VDI_BIG);
    float umin = max((1.0 - min(az * u_far / max(-pe.z, VDI_EPS), VDI_BIG)) * v_aux.w,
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
    vec3 clo = vec3(1.0, 0.0, 1.0);   // which of plo0 are closed
    vec3 slo = (1.0 - step(VDI_PAR, abs(vlo))) * (1.0 - step(VDI_TOL, abs(plo0)));
    vec3 shi = (1.0 - step(VDI_PAR, abs(vhi))) * (1.0 - step(VDI_TOL, abs(phi0)));
    vec3 plo = (1.0 - slo) * plo0 + slo * (2.0 * clo - 1.0);
    vec3 phi = (1.0 - shi) * phi0 + shi * (1.0 - 2.0 * clo);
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
    // l / mu, capped at 2048: with alpha >= 1/255 the exponent is then
    // below -11.6 (kappa within 3.2e-4 of its true value) and stays in
    // the fp16 range.
#ifdef NEW_ORTHO
    float lmu = min(max(uhi - ulo, 0.0), 2048.0);
#else
    float lmu = min(max(uhi - ulo, 0.0) * length(pe), 2048.0);
#endif
    // A thin or opaque box composites alpha wherever the ray crosses it
    // (a step in l, decided by the exact slab test above, not by the
    // rasterizer's snapped edges: the geometry is dilated for that).
    float crosses = step(ulo, uhi);
    float kappa = 1.0 - exp2(v_aux.x * crosses + v_col.a * lmu);
    gl_FragColor = vec4(v_col.rgb * kappa, kappa);
}
