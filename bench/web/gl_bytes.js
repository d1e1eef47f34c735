// gl_bytes.js — injected by run_page.js before any script of the page, so
// that both viewers are measured by the same code. It wraps the WebGL 1/2
// calls that allocate memory and keeps, per texture, buffer and
// renderbuffer object, the bytes of its levels (width x height x depth x
// bytes per texel of the internal format; compressed and mipmapped
// textures are counted as uploaded, level by level). window.__glBytes:
//   live()      {texture_bytes, buffer_bytes, renderbuffer_bytes} of the
//               objects not deleted;
//   firstImage  performance.now() when the first readPixels after a
//               draw call returned (the first image a viewer reads back).
(function () {
  'use strict';
  const GL = WebGLRenderingContext;
  // bytes per texel of sized formats (WebGL 2, ES 3.0 table 3.13)
  const SIZED = {
    0x8229: 1, 0x822B: 2, 0x8051: 3, 0x8058: 4, // R8 RG8 RGB8 RGBA8
    0x822D: 2, 0x822F: 4, 0x881B: 6, 0x881A: 8, // R16F RG16F RGB16F RGBA16F
    0x822E: 4, 0x8230: 8, 0x8815: 12, 0x8814: 16, // R32F RG32F RGB32F RGBA32F
    0x8232: 1, 0x8231: 1, 0x8234: 2, 0x8233: 2, 0x8236: 4, 0x8235: 4, // R8UI R8I R16UI R16I R32UI R32I
    0x8F94: 1, 0x8C41: 3, 0x8C43: 4, 0x8D62: 2, 0x8056: 2, 0x8057: 2, // R8_SNORM SRGB8 SRGB8_A8 RGB565 RGBA4 RGB5_A1
    0x81A5: 2, 0x81A6: 3, 0x8CAC: 4, 0x88F0: 4, 0x8CAD: 8, 0x8C3A: 4, 0x8C3D: 4, 0x8059: 4,
    0x8D48: 1, // STENCIL_INDEX8
  };
  const CHANNELS = { 0x1906: 1, 0x1909: 1, 0x190A: 2, 0x1907: 3, 0x1908: 4, 0x1903: 1, 0x8227: 2,
    0x1902: 2, 0x84F9: 4 }; // ALPHA LUMINANCE LUMINANCE_ALPHA RGB RGBA RED RG DEPTH_COMPONENT DEPTH_STENCIL
  const TYPE = { 0x1401: 1, 0x1400: 1, 0x1403: 2, 0x1402: 2, 0x1405: 4, 0x1404: 4, 0x1406: 4,
    0x140B: 2, 0x8D61: 2, 0x8363: 0, 0x8033: 0, 0x8034: 0 }; // packed 16-bit types: whole texel 2
  function texel(internal, format, type) {
    if (SIZED[internal]) return SIZED[internal];
    const t = TYPE[type];
    if (t === 0) return 2;
    return (CHANNELS[format] || CHANNELS[internal] || 4) * (t || 1);
  }
  const tex = new Map(), buf = new Map(), rb = new Map();
  const state = new WeakMap();
  function st(gl) {
    let s = state.get(gl);
    if (!s) { s = { unit: 0, units: [], buffers: {}, rb: null }; state.set(gl, s); }
    return s;
  }
  function targetKey(target) {
    // cube faces belong to TEXTURE_CUBE_MAP
    return target >= 0x8515 && target <= 0x851A ? 0x8513 : target;
  }
  function boundTex(gl, target) {
    const s = st(gl);
    return (s.units[s.unit] || {})[targetKey(target)];
  }
  function setLevel(obj, key, bytes) {
    if (!obj) return;
    if (!tex.has(obj)) tex.set(obj, new Map());
    tex.get(obj).set(key, bytes);
  }
  const sum = (m) => { let n = 0; for (const v of m.values()) n += v; return n; };
  const api = {
    firstImage: null,
    drew: false,
    live() {
      let t = 0;
      for (const levels of tex.values()) t += sum(levels);
      return { texture_bytes: t, buffer_bytes: sum(buf), renderbuffer_bytes: sum(rb) };
    },
  };
  window.__glBytes = api;
  function wrap(proto, name, after) {
    const orig = proto[name];
    if (!orig) return;
    proto[name] = function (...a) {
      const r = orig.apply(this, a);
      after(this, a, r);
      return r;
    };
  }
  for (const proto of [WebGLRenderingContext.prototype,
    typeof WebGL2RenderingContext !== 'undefined' ? WebGL2RenderingContext.prototype : null]) {
    if (!proto) continue;
    wrap(proto, 'activeTexture', (gl, [u]) => { st(gl).unit = u - GL.TEXTURE0; });
    wrap(proto, 'bindTexture', (gl, [target, t]) => {
      const s = st(gl);
      (s.units[s.unit] = s.units[s.unit] || {})[targetKey(target)] = t;
    });
    wrap(proto, 'deleteTexture', (gl, [t]) => { tex.delete(t); });
    wrap(proto, 'texImage2D', (gl, a) => {
      let w, h, internal = a[2], format, type;
      if (a.length >= 8) { [w, h] = [a[3], a[4]]; format = a[6]; type = a[7]; } else {
        const src = a[5];
        w = src.videoWidth || src.naturalWidth || src.width; h = src.videoHeight || src.naturalHeight || src.height;
        format = a[3]; type = a[4];
      }
      setLevel(boundTex(gl, a[0]), `${a[0]}:${a[1]}`, w * h * texel(internal, format, type));
    });
    wrap(proto, 'texImage3D', (gl, a) => {
      setLevel(boundTex(gl, a[0]), `${a[0]}:${a[1]}`, a[3] * a[4] * a[5] * texel(a[2], a[7], a[8]));
    });
    wrap(proto, 'texStorage2D', (gl, [target, levels, internal, w, h]) => {
      for (let l = 0; l < levels; l++)
        setLevel(boundTex(gl, target), `${target}:${l}`,
          Math.max(1, w >> l) * Math.max(1, h >> l) * texel(internal) * (target === 0x8513 ? 6 : 1));
    });
    wrap(proto, 'texStorage3D', (gl, [target, levels, internal, w, h, d]) => {
      for (let l = 0; l < levels; l++)
        setLevel(boundTex(gl, target), `${target}:${l}`,
          Math.max(1, w >> l) * Math.max(1, h >> l) * (target === 0x8C1A ? d : Math.max(1, d >> l)) * texel(internal));
    });
    wrap(proto, 'compressedTexImage2D', (gl, a) => {
      setLevel(boundTex(gl, a[0]), `${a[0]}:${a[1]}`, a[6] ? a[6].byteLength : 0);
    });
    wrap(proto, 'bindBuffer', (gl, [target, b]) => { st(gl).buffers[target] = b; });
    wrap(proto, 'deleteBuffer', (gl, [b]) => { buf.delete(b); });
    wrap(proto, 'bufferData', (gl, a) => {
      const b = st(gl).buffers[a[0]];
      if (!b) return;
      let n = typeof a[1] === 'number' ? a[1] : a[1] ? a[1].byteLength : 0;
      if (a.length >= 5 && a[4]) n = a[4] * (a[1].BYTES_PER_ELEMENT || 1);
      else if (a.length >= 4 && a[3] && a[1].BYTES_PER_ELEMENT) n -= a[3] * a[1].BYTES_PER_ELEMENT;
      buf.set(b, n);
    });
    wrap(proto, 'bindRenderbuffer', (gl, [, r]) => { st(gl).rb = r; });
    wrap(proto, 'deleteRenderbuffer', (gl, [r]) => { rb.delete(r); });
    wrap(proto, 'renderbufferStorage', (gl, [, internal, w, h]) => {
      const r = st(gl).rb;
      if (r) rb.set(r, w * h * (SIZED[internal] || (internal === 0x81A5 ? 2 : 4)));
    });
    wrap(proto, 'renderbufferStorageMultisample', (gl, [, samples, internal, w, h]) => {
      const r = st(gl).rb;
      if (r) rb.set(r, Math.max(1, samples) * w * h * (SIZED[internal] || 4));
    });
    for (const d of ['drawArrays', 'drawElements', 'drawArraysInstanced', 'drawElementsInstanced', 'drawRangeElements'])
      wrap(proto, d, () => { api.drew = true; });
    wrap(proto, 'readPixels', () => {
      if (api.drew && api.firstImage === null) api.firstImage = performance.now();
    });
  }
}());
