// countres.frag -- writes a pixel's fragment count n (<= 2048) exactly into
// two 8-bit channels: n mod 256 and floor(n / 256).
precision mediump float;
uniform sampler2D u_tex;
varying vec2 v_uv;

void main()
{
    float n = floor(texture2D(u_tex, v_uv).r + 0.5);
    float hi = floor(n / 256.0);
    gl_FragColor = vec4((n - 256.0 * hi) / 255.0, hi / 255.0, 0.0, 1.0);
}
