// walk.vert -- the walk path's one triangle over the viewport (GLSL ES
// 1.00; docs/runtime-gles2.md "The walk"). Each fragment's view ray is
// given by its point on the new camera's near plane (NDC z = -1) in the
// new camera's eye space: homogeneous, linear in NDC, so exact when
// interpolated over a triangle at w = 1 (walk.frag divides).
attribute vec2 a_pos;
uniform mat4 u_ndceye;   // NDC of the new camera -> its eye space (homogeneous)
varying vec4 v_en;

void main()
{
    gl_Position = vec4(a_pos, 0.0, 1.0);
    v_en = u_ndceye * vec4(a_pos, -1.0, 1.0);
}
