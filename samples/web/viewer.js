/* viewer.js — the page's events, files and status; web.c does the GL.
 *
 * Opening a file: the file picker, drag and drop, or ?vdi=URL.
 * Touch: one finger orbits, two fingers pinch to zoom and drag to pan, a
 * double tap resets. Mouse and keys as samples/viewer: left drag orbits,
 * right drag pans, the wheel zooms, R resets, F toggles fullscreen, Esc or
 * Q closes the file. While a gesture lasts the runtime draws at half size
 * (vdi_gles2_set_scale(2)), and at full size once it ends.
 *
 * The test hook (../shared/CLI.md, "The web page"):
 *   index.html?vdi=URL&orbit=D&path=walk|boxes|auto&report=1
 * draws one frame at the file's size, the generating camera turned by D
 * degrees, and writes one JSON object into <pre id="report">.
 *
 * window.vdiViewer.state() gives the camera and the scale in effect, for
 * tests/web/gestures.html. Events only mark the view dirty; one
 * requestAnimationFrame draws it, so nothing is drawn twice per frame. */
'use strict';
(function () {
  const params = new URLSearchParams(location.search);
  const report = params.get('report') === '1';
  const PATHS = { auto: 0, boxes: 1, walk: 2 };
  const PATH_NAMES = ['auto', 'boxes', 'walk'];
  /* web.c's INFO_* indices */
  const INFO = { width: 0, height: 1, supersegments: 2, path: 3, scale: 4, frameMs: 5,
    loadMs: 6, yaw: 7, pitch: 8, zoom: 9, panX: 10, panY: 11, halfFloat: 13, loaded: 14,
    count: 15 };
  const MAX_FILE = 1 << 30;   /* as scene.c: the runtime's own limits do the rest */
  const COARSE = 2;           /* the divisor while moving */
  const TAP_MS = 300, TAP_PX = 12, DOUBLE_TAP_MS = 350, DOUBLE_TAP_PX = 40;

  const canvas = document.getElementById('canvas');
  const statusEl = document.getElementById('status');
  const messageEl = document.getElementById('message');
  const reportEl = document.getElementById('report');
  const fileInput = document.getElementById('file');

  let M = null;               /* the emscripten module, once it runs */
  let infoView = null;        /* Float64Array over web_info(), renewed if memory grows */
  let infoPtr = 0;
  let name = '';
  let loaded = false, dirty = false, frameQueued = false, coarse = false, frames = 0;
  let wheelTimer = 0;

  function info() {
    if (!infoView || infoView.buffer !== M.HEAPF64.buffer)
      infoView = new Float64Array(M.HEAPF64.buffer, infoPtr, INFO.count);
    M._web_info();
    return infoView;
  }

  /* Into <pre id="report">, and as one console line "vdi-report {…}" (no
   * png) for a browser run without virtual time, whose clocks are real
   * (bench/web/native.sh); under --virtual-time-budget the times are virtual. */
  function writeReport(obj) {
    reportEl.textContent = JSON.stringify(obj);
    reportEl.hidden = false;
    console.log('vdi-report ' + JSON.stringify(obj, function (k, v) {
      return k === 'png' ? undefined : v;   /* the log line without the image */
    }));
  }

  /* One sentence on the page; nothing of the file stays drawn. */
  function fail(sentence) {
    loaded = false;
    canvas.hidden = true;
    messageEl.textContent = sentence;
    messageEl.hidden = false;
    statusEl.textContent = name ? name + ': not shown.' : 'No file open.';
    if (report)
      writeReport({ ok: false, error: sentence });
  }

  /* ---- the drawing buffer: CSS size × devicePixelRatio ---------------- */
  function fitCanvas() {
    if (report)
      return;                 /* the hook draws at the file's size */
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
    const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) {
      canvas.width = w;
      canvas.height = h;
      redraw();
    }
  }

  /* One frame per change, on the next animation frame; and 100 ms later
   * at the latest, where the browser delivers no animation frames (a
   * hidden iframe, a headless browser's virtual time): whichever comes
   * first draws, the other finds nothing to do. */
  function redraw() {
    dirty = true;
    if (!frameQueued && loaded) {
      frameQueued = true;
      requestAnimationFrame(frame);
      setTimeout(frame, 100);
    }
  }

  function frame() {
    frameQueued = false;
    if (!dirty || !loaded)
      return;
    dirty = false;
    if (M._web_draw(canvas.width, canvas.height) !== 0) {
      fail(M.UTF8ToString(M._web_error()));
      return;
    }
    frames++;
    showStatus();
  }

  function showStatus() {
    const a = info();
    statusEl.textContent = name + ' · ' + a[INFO.width] + '×' + a[INFO.height] + ' · ' +
      a[INFO.supersegments] + ' supersegments · ' + PATH_NAMES[a[INFO.path]] + ' · ' +
      a[INFO.frameMs].toFixed(1) + ' ms' + (a[INFO.scale] > 1 ? ' (coarse)' : '');
  }

  function setCoarse(on) {
    if (on === coarse || !loaded)
      return;
    coarse = on;
    M._web_set_scale(on ? COARSE : 1);
    redraw();
  }

  /* ---- files ----------------------------------------------------------- */
  function load(fileName, buffer, t0) {
    const path = params.get('path') || 'auto';
    name = fileName;
    loaded = false;
    messageEl.hidden = true;
    if (!(path in PATHS))
      return fail('The parameter path must be walk, boxes or auto, not "' + path + '".');
    if (buffer.byteLength > MAX_FILE)
      return fail(fileName + ' is ' + Math.round(buffer.byteLength / 1048576) +
                  ' MiB, more than the 1 GiB this viewer reads in a browser.');
    const n = M.lengthBytesUTF8(fileName) + 1;
    const namePtr = M._malloc(n);
    const data = M._malloc(Math.max(1, buffer.byteLength));
    if (!namePtr || !data) {
      M._free(namePtr);
      M._free(data);
      return fail(fileName + ' is larger than this browser lets the viewer hold in memory.');
    }
    M.stringToUTF8(fileName, namePtr, n);
    M.HEAPU8.set(new Uint8Array(buffer), data);
    const rc = M._web_load(namePtr, data, buffer.byteLength, PATHS[path]);
    M._free(data);
    M._free(namePtr);
    if (rc !== 0)
      return fail(M.UTF8ToString(M._web_error()));
    const loadMs = performance.now() - t0;
    loaded = true;
    coarse = false;
    M._web_reset(orbitParam());
    canvas.hidden = false;
    if (report)
      return reportFrame(loadMs);
    fitCanvas();
    redraw();
  }

  function orbitParam() {
    const d = Number(params.get('orbit') || 0);
    return isFinite(d) ? d : 0;
  }

  function loadUrl(url) {
    const t0 = performance.now();
    const fileName = decodeURIComponent(url.split('?')[0].split('/').pop() || url);
    fetch(url).then(function (r) {
      if (!r.ok)
        throw new Error('the server answered ' + r.status + ' ' + r.statusText);
      return r.arrayBuffer();
    }).then(function (b) { load(fileName, b, t0); }, function (e) {
      name = fileName;
      fail('Could not fetch ' + url + ': ' + (e && e.message ? e.message : e) + '.');
    });
  }

  function loadFile(file) {
    const t0 = performance.now();
    file.arrayBuffer().then(function (b) { load(file.name, b, t0); }, function (e) {
      name = file.name;
      fail('Could not read ' + file.name + ': ' + (e && e.message ? e.message : e) + '.');
    });
  }

  /* ---- the test hook's one frame --------------------------------------- */
  function reportFrame(loadMs) {
    const a = info();
    const w = a[INFO.width], h = a[INFO.height];
    canvas.width = w;
    canvas.height = h;
    /* frame_ms is the second draw of the view: the first includes what
     * the GL compiles lazily at its first draw (seconds on llvmpipe) */
    if (M._web_draw(w, h) !== 0 || M._web_draw(w, h) !== 0)
      return fail(M.UTF8ToString(M._web_error()));
    let frameMs = info()[INFO.frameMs];
    const png = framePng(w, h);
    if (!png)
      return fail('The browser has no memory left to read the frame back.');
    /* &frames=N (bench/web, beyond the contract): then N frames moving 1°
     * per frame from D, as `vdi render --repeat N`; frame_ms is their
     * median and frames_ms each one. */
    const n = Math.floor(Number(params.get('frames') || 1));
    const series = [];
    for (let k = 0; n > 1 && k < n; k++) {
      M._web_reset(orbitParam() + k);
      if (M._web_draw(w, h) !== 0)
        return fail(M.UTF8ToString(M._web_error()));
      series.push(info()[INFO.frameMs]);
    }
    if (series.length) {
      const s = series.slice().sort(function (x, y) { return x - y; });
      frameMs = s.length % 2 ? s[s.length >> 1] : 0.5 * (s[s.length / 2 - 1] + s[s.length / 2]);
    }
    const result = Object.assign({ ok: true, path: PATH_NAMES[info()[INFO.path]],
      frame_ms: frameMs, load_ms: loadMs, width: w, height: h, png: png },
      series.length ? { frames_ms: series } : {});
    if (params.get('lose') === '1')
      return loseAndRestore(w, h, result);
    writeReport(result);
  }

  /* The drawing buffer as a PNG data URL (8-bit RGB over black), or null. */
  function framePng(w, h) {
    const p = M._web_read_rgba(w, h);
    if (!p)
      return null;
    const c2 = document.createElement('canvas');
    c2.width = w;
    c2.height = h;
    const g = c2.getContext('2d');
    const img = g.createImageData(w, h);
    img.data.set(M.HEAPU8.subarray(p, p + w * h * 4));
    g.putImageData(img, 0, 0);
    return c2.toDataURL('image/png');
  }

  /* &lose=1 (tests/web, beyond the contract): after the frame, the context
   * is lost and restored through WEBGL_lose_context, as a phone's browser
   * does to a page it sends to the background. The report adds
   * draw_while_lost (web_draw's result then: 0, nothing drawn),
   * png_restored, the view drawn again once web.c has rebuilt the GPU
   * objects (vdi_gles2_restore), and half_float / half_float_restored,
   * whether the RGBA16F target drew each frame. */
  function loseAndRestore(w, h, result) {
    const gl = canvas.getContext('webgl');
    const ext = gl && gl.getExtension('WEBGL_lose_context');
    if (!ext)
      return fail('This browser has no WEBGL_lose_context to test a lost context with.');
    result.half_float = info()[INFO.halfFloat];
    canvas.addEventListener('webglcontextlost', function () {
      result.draw_while_lost = M._web_draw(w, h);
      setTimeout(function () { ext.restoreContext(); }, 0);
    }, { once: true });
    canvas.addEventListener('webglcontextrestored', function () {
      if (M._web_draw(w, h) !== 0)
        return fail(M.UTF8ToString(M._web_error()));
      result.png_restored = framePng(w, h);
      result.half_float_restored = info()[INFO.halfFloat];
      writeReport(result);
    }, { once: true });
    ext.loseContext();
  }

  /* ---- gestures -------------------------------------------------------- */
  /* At most two pointers are followed; their records are made once. */
  const slots = [0, 1].map(function () {
    return { id: -1, x: 0, y: 0, x0: 0, y0: 0, t0: 0, button: 0, mouse: false };
  });
  let active = 0;             /* pointers down */
  let moved = false;          /* the gesture moved past a tap */
  let lastTap = { t: -1e9, x: 0, y: 0 };
  let pinch = { d: 0, cx: 0, cy: 0 };

  function slotOf(id) {
    for (let i = 0; i < 2; i++)
      if (slots[i].id === id)
        return slots[i];
    return null;
  }

  function dprX() { return canvas.clientWidth ? canvas.width / canvas.clientWidth : 1; }
  function dprY() { return canvas.clientHeight ? canvas.height / canvas.clientHeight : 1; }

  function startPinch() {
    const a = slots[0], b = slots[1];
    pinch.d = Math.hypot(a.x - b.x, a.y - b.y);
    pinch.cx = 0.5 * (a.x + b.x);
    pinch.cy = 0.5 * (a.y + b.y);
  }

  function down(id, x, y, mouse, button, t) {
    if (!loaded || slotOf(id) || active === 2)
      return;
    const s = slots[0].id < 0 ? slots[0] : slots[1];
    s.id = id; s.x = s.x0 = x; s.y = s.y0 = y; s.t0 = t; s.button = button; s.mouse = mouse;
    active++;
    if (active === 1)
      moved = false;
    if (active === 2) {
      moved = true;           /* a two-finger gesture is never a tap */
      startPinch();
    }
    setCoarse(true);
  }

  function move(id, x, y) {
    const s = slotOf(id);
    if (!s || !loaded)
      return;
    const dx = x - s.x, dy = y - s.y;
    s.x = x;
    s.y = y;
    if (Math.hypot(x - s.x0, y - s.y0) > TAP_PX)
      moved = true;
    if (active === 2) {
      const a = slots[0], b = slots[1];
      const d = Math.hypot(a.x - b.x, a.y - b.y);
      const cx = 0.5 * (a.x + b.x), cy = 0.5 * (a.y + b.y);
      if (pinch.d > 0 && d > 0)
        M._web_zoom(Math.log(d / pinch.d) / Math.log(1.1));
      M._web_pan((cx - pinch.cx) * dprX(), (cy - pinch.cy) * dprY(), canvas.height);
      pinch.d = d; pinch.cx = cx; pinch.cy = cy;
    } else if (s.mouse && s.button === 2) {
      M._web_pan(dx * dprX(), dy * dprY(), canvas.height);
    } else {
      M._web_drag(dx, dy);
    }
    redraw();
  }

  /* t < 0: the browser cancelled the contact (never a tap) */
  function up(id, x, y, t) {
    const s = slotOf(id);
    if (!s)
      return;
    const tap = t >= 0 && !s.mouse && !moved && active === 1 && t - s.t0 < TAP_MS;
    s.id = -1;
    active--;
    if (active === 1) {
      /* from two fingers back to one: orbit on from where it is */
      moved = true;
    }
    if (tap) {
      if (t - lastTap.t < DOUBLE_TAP_MS &&
          Math.hypot(x - lastTap.x, y - lastTap.y) < DOUBLE_TAP_PX) {
        resetView();
        lastTap.t = -1e9;
      } else {
        lastTap.t = t; lastTap.x = x; lastTap.y = y;
      }
    }
    if (active === 0)
      setCoarse(false);
  }

  function resetView() {
    if (!loaded)
      return;
    M._web_reset(0);
    redraw();
  }

  function wheel(e) {
    if (!loaded)
      return;
    e.preventDefault();
    const unit = e.deltaMode === 1 ? 3 : e.deltaMode === 2 ? 0.1 : 100;
    M._web_zoom(-e.deltaY / unit);
    setCoarse(true);
    clearTimeout(wheelTimer);
    wheelTimer = setTimeout(function () { if (active === 0) setCoarse(false); }, 250);
    redraw();
  }

  function key(e) {
    if (e.ctrlKey || e.metaKey || e.altKey)
      return;
    const k = e.key.toLowerCase();
    if (k === 'r') {
      resetView();
    } else if (k === 'f') {
      if (document.fullscreenElement)
        document.exitFullscreen();
      else if (document.documentElement.requestFullscreen)
        document.documentElement.requestFullscreen();
    } else if (k === 'q' || k === 'escape') {
      closeFile();
    }
  }

  function closeFile() {
    if (!loaded)
      return;
    loaded = false;
    canvas.hidden = true;
    name = '';
    M._web_close();
    statusEl.textContent = 'No file open.';
  }

  /* Pointer Events where the browser has them (every current one); Touch
   * and mouse events otherwise. ?input=touch forces the second set, which
   * is how tests/web/gestures.html drives both. */
  function listen() {
    const pointer = window.PointerEvent && params.get('input') !== 'touch';
    if (pointer) {
      canvas.addEventListener('pointerdown', function (e) {
        try {
          canvas.setPointerCapture(e.pointerId);   /* moves outside the canvas still count */
        } catch (err) { /* a pointer the browser does not know (synthesized) */ }
        down(e.pointerId, e.clientX, e.clientY, e.pointerType === 'mouse', e.button,
             e.timeStamp);
      });
      canvas.addEventListener('pointermove', function (e) { move(e.pointerId, e.clientX, e.clientY); });
      canvas.addEventListener('pointerup', function (e) { up(e.pointerId, e.clientX, e.clientY, e.timeStamp); });
      canvas.addEventListener('pointercancel', function (e) { up(e.pointerId, e.clientX, e.clientY, -1); });
    } else {
      const each = function (e, f) {
        e.preventDefault();
        for (let i = 0; i < e.changedTouches.length; i++) {
          const t = e.changedTouches[i];
          f(t.identifier, t.clientX, t.clientY, e.timeStamp);
        }
      };
      canvas.addEventListener('touchstart', function (e) {
        each(e, function (id, x, y, t) { down(id, x, y, false, 0, t); });
      }, { passive: false });
      canvas.addEventListener('touchmove', function (e) { each(e, move); }, { passive: false });
      canvas.addEventListener('touchend', function (e) { each(e, up); }, { passive: false });
      canvas.addEventListener('touchcancel', function (e) {
        each(e, function (id, x, y) { up(id, x, y, -1); });
      }, { passive: false });
      canvas.addEventListener('mousedown', function (e) {
        down('mouse', e.clientX, e.clientY, true, e.button, e.timeStamp);
      });
      window.addEventListener('mousemove', function (e) { move('mouse', e.clientX, e.clientY); });
      window.addEventListener('mouseup', function (e) { up('mouse', e.clientX, e.clientY, e.timeStamp); });
    }
    canvas.addEventListener('wheel', wheel, { passive: false });
    /* web.c rebuilds the GPU objects on restore; the frame is drawn here */
    canvas.addEventListener('webglcontextrestored', redraw);
    canvas.addEventListener('contextmenu', function (e) { e.preventDefault(); });
    window.addEventListener('keydown', key);
    window.addEventListener('resize', fitCanvas);
    window.addEventListener('orientationchange', fitCanvas);
    if (window.ResizeObserver)
      new ResizeObserver(fitCanvas).observe(canvas);
    fileInput.addEventListener('change', function () {
      if (fileInput.files.length)
        loadFile(fileInput.files[0]);
      fileInput.value = '';
    });
    document.addEventListener('dragover', function (e) {
      e.preventDefault();
      document.body.classList.add('dragging');
    });
    document.addEventListener('dragleave', function () { document.body.classList.remove('dragging'); });
    document.addEventListener('drop', function (e) {
      e.preventDefault();
      document.body.classList.remove('dragging');
      if (e.dataTransfer && e.dataTransfer.files.length)
        loadFile(e.dataTransfer.files[0]);
    });
  }

  function start() {
    M = window.Module;
    infoPtr = M._web_info();
    if (M._web_init() !== 0)
      return fail(M.UTF8ToString(M._web_error()));
    listen();
    const url = params.get('vdi');
    if (url)
      loadUrl(url);
    else if (report)
      fail('The test hook needs ?vdi=URL.');
  }

  window.vdiViewer = {
    /* the camera (orbit.h's numbers), the divisor in effect and the frames drawn */
    state: function () {
      if (!M)
        return { loaded: false };
      const a = info();
      return { loaded: loaded, yaw: a[INFO.yaw], pitch: a[INFO.pitch], zoom: a[INFO.zoom],
        pan: [a[INFO.panX], a[INFO.panY]], scale: loaded ? a[INFO.scale] : 0, frames: frames,
        width: canvas.width, height: canvas.height };
    }
  };

  /* The wasm is fetched here and handed to emscripten's loader, which then
   * compiles it synchronously (WASM_ASYNC_COMPILATION=0: main has run
   * before chromium --dump-dom reads the page; the loader itself cannot
   * fetch synchronously on a page's main thread). */
  window.Module = {
    canvas: canvas,
    onRuntimeInitialized: start,
    onAbort: function (what) { fail('The viewer stopped on an internal error: ' + what + '.'); },
    print: function (s) { console.log(s); },
    printErr: function (s) { console.warn(s); }
  };
  fetch('vdi.wasm').then(function (r) {
    if (!r.ok)
      throw new Error('the server answered ' + r.status + ' ' + r.statusText);
    return r.arrayBuffer();
  }).then(function (b) {
    window.Module.wasmBinary = b;
    const s = document.createElement('script');
    s.src = 'vdi.js';
    s.onerror = function () { fail('Could not fetch the viewer\'s vdi.js.'); };
    document.body.appendChild(s);
  }, function (e) {
    fail('Could not fetch the viewer\'s vdi.wasm: ' + (e && e.message ? e.message : e) + '.');
  });
})();
