// count.frag -- adds 1 per rasterised fragment (additive blending into the
// RGBA16F target: integers are exact up to 2048 per pixel).
precision mediump float;

void main()
{
    gl_FragColor = vec4(1.0);
}
