// box.frag -- opacity-corrected compositing of one back-face fragment of a
// frustum (paper Alg. 2, Eq. 6), GLSL ES 1.00. Defines as in box.vert.
// The fragment P lies on the box's exit face. Going back along the view
// ray, X(u) = P + u V (V = E - P for a perspective camera, the unit
// direction towards the viewer for an orthographic one), each constraint
// g(X(u)) = g(P) + u g(V) stays >= 0 until u = g(P) / -g(V); the entry is
// the smallest such u, bounded by the near plane. Then l = u |V| and
// kappa = 1 - (1 - alpha)^(l / mu) = 1 - exp2(log2(1 - alpha) * u |V| / mu)
// (never pow()); a thin box (mu = 0) composites kappa = alpha.
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#define VDI_EPS 1.0e-30
#define VDI_BIG 1.0e30
#else
precision mediump float;
#define VDI_EPS 6.1035156e-5
#define VDI_BIG 16384.0
#endif

uniform float u_near;        // near-plane depth of the new camera

varying vec3 v_plo, v_phi;
varying vec3 v_klo, v_khi;
varying vec4 v_col;
varying vec3 v_aux;

void main()
{
    vec3 plo = max(v_plo, 0.0);
    vec3 phi = max(v_phi, 0.0);
#ifdef NEW_ORTHO
    vec3 vlo = v_klo;
    vec3 vhi = v_khi;
    float umax = v_aux.z - u_near;
#else
    vec3 vlo = v_klo - plo;
    vec3 vhi = v_khi - phi;
    float umax = 1.0 - u_near / v_aux.z;
#endif
    // A constraint with g(V) >= 0 never binds going back (this includes
    // the exit face itself, where g(P) = 0): it contributes VDI_BIG.
    vec3 u3 = min(plo / max(-vlo, VDI_EPS) + step(0.0, vlo) * VDI_BIG,
                  phi / max(-vhi, VDI_EPS) + step(0.0, vhi) * VDI_BIG);
    float u = clamp(min(min(u3.x, u3.y), u3.z), 0.0, max(umax, 0.0));
    // l / mu, capped at 2048: with alpha >= 1/255 the exponent is then
    // below -11.6 (kappa within 3.2e-4 of its true value) and stays in
    // the fp16 range.
    float lmu = min(u * v_aux.y, 2048.0);
    float kappa = 1.0 - exp2(v_aux.x + v_col.a * lmu);
    gl_FragColor = vec4(v_col.rgb * kappa, kappa);
}
