// resolve.frag -- composites the RGBA16F accumulation target (premultiplied)
// over the caller's framebuffer; the blend is ONE, ONE_MINUS_SRC_ALPHA.
precision mediump float;
uniform sampler2D u_tex;
varying vec2 v_uv;

void main()
{
    gl_FragColor = texture2D(u_tex, v_uv);
}
