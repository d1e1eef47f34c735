// vtk_bench.js — the vtk.js side of `make bench-web` (bench/web/README.md).
// Bundled by esbuild into build/bench-web/vtk_bench.js; vtk.html loads it.
// `vtk.html?cfg=URL` reads the JSON that bench/web/bench_web.sh writes:
//   { vti, size, vmin, vmax, tf: [[x, r, g, b, a]…] (x normalised over
//     vmin…vmax, a per unit length), unit_distance, sample_distance,
//     max_samples, angles: [{orbit, cameras: [vtkCamera parameters…]}] }
// It loads the volume with vtkXMLImageDataReader, draws it with vtkVolume +
// vtkVolumeMapper at vtk.js's own recommended settings (what follows says
// where a setting differs from a vtk.js default and why), and writes one
// JSON object into <pre id="report">:
//   { ok, first_ms, load_ms, angles: [{orbit, frame_ms, frames_ms: […],
//     png}], sample_distance, vtk_warnings } or { ok: false, error }.
import '@kitware/vtk.js/Rendering/Profiles/Volume';
import vtkGenericRenderWindow from '@kitware/vtk.js/Rendering/Misc/GenericRenderWindow';
import vtkVolume from '@kitware/vtk.js/Rendering/Core/Volume';
import vtkVolumeMapper from '@kitware/vtk.js/Rendering/Core/VolumeMapper';
import vtkColorTransferFunction from '@kitware/vtk.js/Rendering/Core/ColorTransferFunction';
import vtkPiecewiseFunction from '@kitware/vtk.js/Common/DataModel/PiecewiseFunction';
import vtkXMLImageDataReader from '@kitware/vtk.js/IO/XML/XMLImageDataReader';

const report = (obj) => {
  document.getElementById('report').textContent = JSON.stringify(obj);
};

function median(xs) {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : 0.5 * (s[m - 1] + s[m]);
}

function setCamera(cam, c) {
  cam.setPosition(...c.position);
  cam.setFocalPoint(...c.focalPoint);
  cam.setViewUp(...c.viewUp);
  cam.setParallelProjection(!!c.parallelProjection);
  if (c.parallelProjection) cam.setParallelScale(c.parallelScale);
  else cam.setViewAngle(c.viewAngle);
  cam.setClippingRange(...c.clippingRange);
}

// The frame as `vdi render` writes it: 8-bit RGB over black, top row first.
// The renderer's background is opaque black, so the framebuffer's RGB is
// already the composite over black.
function framePNG(gl, w, h) {
  const px = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  const cv = document.createElement('canvas');
  cv.width = w;
  cv.height = h;
  const ctx = cv.getContext('2d');
  const img = ctx.createImageData(w, h);
  for (let y = 0; y < h; y++)
    for (let x = 0; x < w; x++) {
      const s = ((h - 1 - y) * w + x) * 4, d = (y * w + x) * 4;
      img.data[d] = px[s];
      img.data[d + 1] = px[s + 1];
      img.data[d + 2] = px[s + 2];
      img.data[d + 3] = 255;
    }
  ctx.putImageData(img, 0, 0);
  return cv.toDataURL('image/png');
}

async function main() {
  const warnings = [];
  const warn = console.warn;
  console.warn = (...a) => { warnings.push(a.join(' ')); warn(...a); };
  const cfgUrl = new URLSearchParams(location.search).get('cfg');
  if (!cfgUrl) throw new Error('no ?cfg=URL');
  const cfg = await (await fetch(cfgUrl)).json();
  const t0 = performance.now();

  // Load: download, then vtk.js's own reader (zlib blocks inflated by fflate).
  const buf = await (await fetch(cfg.vti)).arrayBuffer();
  const reader = vtkXMLImageDataReader.newInstance();
  reader.parseAsArrayBuffer(buf);
  const image = reader.getOutputData(0);

  const container = document.getElementById('view');
  container.style.width = `${cfg.size}px`;
  container.style.height = `${cfg.size}px`;
  const grw = vtkGenericRenderWindow.newInstance({ background: [0, 0, 0], listenWindowResize: false });
  grw.setContainer(container);
  grw.resize();
  const renderer = grw.getRenderer();
  const renderWindow = grw.getRenderWindow();
  const glWin = grw.getApiSpecificRenderWindow();
  glWin.setSize(cfg.size, cfg.size);

  const mapper = vtkVolumeMapper.newInstance();
  mapper.setInputData(image);
  // Our sample distance, in world units, fixed: vtk.js's default is 1 and
  // it may change it while the interactor is animating; we draw still
  // frames only, with no interaction (neither viewer drops quality here).
  mapper.setSampleDistance(cfg.sample_distance);
  mapper.setAutoAdjustSampleDistances(false);
  mapper.setMaximumSamplesPerRay(cfg.max_samples);

  const v = cfg.vmin, s = cfg.vmax - cfg.vmin;
  const ctf = vtkColorTransferFunction.newInstance();
  const ofun = vtkPiecewiseFunction.newInstance();
  for (const [x, r, g, b, a] of cfg.tf) {
    ctf.addRGBPoint(v + x * s, r, g, b);   // data units: our presets are on (value - vmin) / (vmax - vmin)
    ofun.addPoint(v + x * s, a);
  }
  const actor = vtkVolume.newInstance();
  actor.setMapper(mapper);
  const prop = actor.getProperty();
  prop.setRGBTransferFunction(0, ctf);
  prop.setScalarOpacity(0, ofun);
  // Our opacity is per voxel length (the smallest spacing): vtk.js turns
  // a into 1 - (1 - a)^(sampleDistance / unitDistance), ours into
  // 1 - (1 - a)^(step / voxel) (encoder/raycast.c, Eq. 2): the same law
  // when unitDistance is the voxel length in world units.
  prop.setScalarOpacityUnitDistance(0, cfg.unit_distance);
  prop.setInterpolationTypeToLinear();
  prop.setShade(false);
  prop.setUseGradientOpacity(0, false);
  renderer.addVolume(actor);

  const gl = glWin.getContext();
  const px = new Uint8Array(4);
  const cam = renderer.getActiveCamera();
  const draw = (c) => {
    setCamera(cam, c);
    renderWindow.render();
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);   // closes the frame
  };

  // First image: the generating view, drawn and read back.
  draw(cfg.angles[0].cameras[0]);
  const first = performance.now();
  const angles = [];
  for (const a of cfg.angles) {
    const frames = [];
    let png = null;
    for (let k = 0; k < a.cameras.length; k++) {
      const f0 = performance.now();
      draw(a.cameras[k]);
      frames.push(performance.now() - f0);
      if (k === 0) png = framePNG(gl, cfg.size, cfg.size);
    }
    angles.push({ orbit: a.orbit, frame_ms: median(frames), frames_ms: frames, png });
  }
  report({
    ok: true,
    first_ms: first,
    load_ms: first - t0,
    sample_distance: mapper.getSampleDistance(),
    unit_distance: prop.getScalarOpacityUnitDistance(0),
    dims: image.getDimensions(),
    spacing: image.getSpacing(),
    renderer: (() => {
      const e = gl.getExtension('WEBGL_debug_renderer_info');
      return e ? gl.getParameter(e.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
    })(),
    angles,
    vtk_warnings: warnings,
  });
}

main().catch((e) => report({ ok: false, error: String(e && e.stack ? e.stack : e) }));
