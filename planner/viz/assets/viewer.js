// mcdpr viewer: draws the scene JSON (planner/viz/scene.py) with three.js (global THREE,
// inlined above). World frame z up, metres, seconds (a path.json: state index), newtons.
// window.mcdprViewer is the hook tests and scripts use: setTime(t), play(), pause(), ...
(function () {
  "use strict";
  const marks = { script: performance.now() };  // ms since navigation started
  const S = JSON.parse(document.getElementById("scene-data").textContent);
  marks.parsed = performance.now();
  const T = THREE;
  const $ = (id) => document.getElementById(id);
  const F = S.frames;
  const nF = F.t.length;
  const m = S.cables.length;
  const p = S.bases.length;
  const PALETTE = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#d62728"];
  const tUnit = S.time_label.startsWith("time") ? " s" : "";
  const axisName = S.time_label.replace(/ \[s\]$/, "");

  // ---------- renderer, camera, controls
  const view = $("view");
  let renderer;
  try {
    renderer = new T.WebGLRenderer({ antialias: true, preserveDrawingBuffer: false });
  } catch (err) {
    view.innerHTML = '<div id="nogl">This browser gives no WebGL context: the 3-D view cannot be drawn.</div>';
    console.warn("mcdpr viewer: no WebGL", err);
    renderer = null;
  }
  const scene = new T.Scene();
  scene.background = new T.Color(0xf2f4f7);
  const camera = new T.PerspectiveCamera(45, 1, 0.02, 1000);
  camera.up.set(0, 0, 1);
  const [[x0, y0], [x1, y1]] = S.floor;
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2, span = Math.max(x1 - x0, y1 - y0, 1);
  let controls = null;
  if (renderer) {
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    view.appendChild(renderer.domElement);
    controls = new T.OrbitControls(camera, renderer.domElement);
    controls.target.set(cx, cy, 0.3);
    controls.enableDamping = false;
    controls.addEventListener("change", () => draw());
  }
  camera.position.set(cx - 0.12 * span, cy - 0.5 * span, 0.62 * span);
  camera.lookAt(cx, cy, 0.3);
  scene.add(new T.HemisphereLight(0xffffff, 0x8899aa, 1.6));
  const sun = new T.DirectionalLight(0xffffff, 1.6);
  sun.position.set(cx + span, cy - span, 2 * span);
  scene.add(sun);

  // ---------- helpers
  const mat = (color, opts) => new T.MeshLambertMaterial(Object.assign({ color }, opts || {}));
  function line(points, color, opts) {
    const g = new T.BufferGeometry().setFromPoints(points.map((q) => new T.Vector3(q[0], q[1], q[2] || 0)));
    const l = new T.Line(g, new T.LineBasicMaterial(Object.assign({ color }, opts || {})));
    scene.add(l);
    return l;
  }
  function label(text, pos, size, color) {
    const c = document.createElement("canvas");
    const ctx = c.getContext("2d");
    const fs = 48;
    ctx.font = `${fs}px sans-serif`;
    const w = Math.ceil(ctx.measureText(text).width) + 16;
    c.width = w; c.height = fs + 16;
    ctx.font = `${fs}px sans-serif`;
    ctx.fillStyle = "rgba(255,255,255,0.75)";
    ctx.fillRect(0, 0, c.width, c.height);
    ctx.fillStyle = color || "#222";
    ctx.textBaseline = "middle";
    ctx.fillText(text, 8, c.height / 2);
    const tex = new T.CanvasTexture(c);
    tex.colorSpace = T.SRGBColorSpace;
    const sp = new T.Sprite(new T.SpriteMaterial({ map: tex, depthTest: false }));
    sp.scale.set(size * c.width / c.height, size, 1);
    sp.position.set(pos[0], pos[1], pos[2]);
    sp.renderOrder = 10;
    scene.add(sp);
    return sp;
  }

  // ---------- floor
  const floor = new T.Mesh(new T.PlaneGeometry(x1 - x0, y1 - y0), mat(0xffffff));
  floor.position.set(cx, cy, 0);
  scene.add(floor);
  const grid = new T.GridHelper(Math.ceil(span), Math.ceil(span), 0xc8ccd2, 0xdde0e4);
  grid.rotation.x = Math.PI / 2;
  grid.position.set(cx, cy, 0.001);
  scene.add(grid);
  line([[x0, y0, 0.002], [x1, y0, 0.002], [x1, y1, 0.002], [x0, y1, 0.002], [x0, y0, 0.002]], 0x666666);
  const labelSize = Math.max(0.08, span / 50);

  // ---------- obstacles
  for (const o of S.obstacles) {
    let mesh, top;
    if (o.shape === "box") {
      mesh = new T.Mesh(new T.BoxGeometry(o.size[0], o.size[1], o.size[2]), mat(0x9aa0a8));
      mesh.position.set(o.center[0], o.center[1], o.center[2]);
      mesh.rotation.z = o.yaw;
      top = o.center[2] + o.size[2] / 2;
    } else {
      mesh = new T.Mesh(new T.CylinderGeometry(o.radius, o.radius, o.height, 40), mat(0x9aa0a8));
      mesh.rotation.x = Math.PI / 2;
      mesh.position.set(o.center[0], o.center[1], o.height / 2);
      top = o.height;
    }
    scene.add(mesh);
    label(o.name, [o.center[0], o.center[1], top + 1.2 * labelSize], labelSize, "#444");
  }

  // ---------- planned paths and way-points
  line(S.paths.platform, 0x111111, { transparent: true, opacity: 0.7 });
  S.paths.bases.forEach((pts, j) => line(pts.map((q) => [q[0], q[1], 0.004]), PALETTE[j % 10], { transparent: true, opacity: 0.8 }));
  for (const w of S.waypoints) {
    const star = new T.Mesh(new T.OctahedronGeometry(Math.max(0.03, span / 250)), mat(0xffbf00));
    star.position.set(w.position[0], w.position[1], w.position[2]);
    scene.add(star);
    label(w.label, [w.position[0], w.position[1], w.position[2] + 2.2 * labelSize], labelSize, "#7a5200");
  }

  // ---------- bases: body, footprint (support polygon of the contacts), heading arrow
  const baseGroups = S.bases.map((b, j) => {
    const g = new T.Group();
    const color = PALETTE[j % 10];
    let body;
    if (b.footprint) {
      const sh = new T.Shape(b.footprint.map((q) => new T.Vector2(q[0], q[1])));
      body = new T.Mesh(new T.ExtrudeGeometry(sh, { depth: b.height, bevelEnabled: false }), mat(color, { transparent: true, opacity: 0.55 }));
    } else {
      body = new T.Mesh(new T.CylinderGeometry(b.radius, b.radius, b.height, 32), mat(color, { transparent: true, opacity: 0.55 }));
      body.rotation.x = Math.PI / 2;
      body.position.z = b.height / 2;
    }
    g.add(body);
    const c = b.contacts.map((q) => new T.Vector3(q[0], q[1], 0.006));
    c.push(c[0].clone());
    g.add(new T.Line(new T.BufferGeometry().setFromPoints(c), new T.LineBasicMaterial({ color })));
    const r = b.radius || Math.max(...b.contacts.map((q) => Math.hypot(q[0], q[1])));
    const arrow = new T.ArrowHelper(new T.Vector3(1, 0, 0), new T.Vector3(0, 0, b.height + 0.01), 1.3 * r, 0x111111, 0.35 * r, 0.22 * r);
    g.add(arrow);
    scene.add(g);
    return g;
  });

  // ---------- cables (cylinders coloured by tension) and platform
  const cableR = Math.max(0.008, span / 450);
  const unitY = new T.Vector3(0, 1, 0);
  const cables = S.cables.map(() => {
    const c = new T.Mesh(new T.CylinderGeometry(cableR, cableR, 1, 8), new T.MeshBasicMaterial({ color: 0x888888 }));
    scene.add(c);
    return c;
  });
  let platform;
  if (S.platform.size) {
    platform = new T.Mesh(new T.BoxGeometry(S.platform.size[0], S.platform.size[1], S.platform.size[2]), mat(0xd62728));
  } else {
    platform = new T.Mesh(new T.SphereGeometry(Math.max(S.platform.radius || 0.05, span / 110), 24, 16), mat(0xd62728));
  }
  scene.add(platform);

  // ---------- tension colours: blue at t_min (slack), green mid-range, red at t_max
  const RAMP = [[0x21, 0x66, 0xac], [0x1a, 0x98, 0x50], [0xd7, 0x30, 0x27]];
  function tensionColor(tn, i) {
    const c = S.cables[i];
    if (tn === null || !isFinite(tn)) return new T.Color(0x999999);
    const r = Math.min(1, Math.max(0, (tn - c.t_min) / Math.max(c.t_max - c.t_min, 1e-9)));
    const s = r * 2, k = Math.min(1, Math.floor(s)), a = s - k;
    const A = RAMP[k], B = RAMP[Math.min(2, k + 1)];
    return new T.Color((A[0] + a * (B[0] - A[0])) / 255, (A[1] + a * (B[1] - A[1])) / 255, (A[2] + a * (B[2] - A[2])) / 255);
  }

  // ---------- state at time t (linear interpolation between display frames)
  function locate(t) {
    let lo = 0, hi = nF - 1;
    if (t <= F.t[0]) return [0, 0, 0];
    if (t >= F.t[hi]) return [hi, hi, 0];
    while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (F.t[mid] <= t) lo = mid; else hi = mid; }
    return [lo, hi, (t - F.t[lo]) / (F.t[hi] - F.t[lo])];
  }
  const lerp = (a, b, s) => a + s * (b - a);
  const lerpN = (a, b, s) => (a === null || b === null ? null : lerp(a, b, s));
  const tmpA = new T.Vector3(), tmpB = new T.Vector3(), tmpD = new T.Vector3();
  let current = F.t[0];
  function apply(t) {
    current = Math.min(Math.max(t, F.t[0]), F.t[nF - 1]);
    const [i, k, s] = locate(current);
    const P0 = F.platform[i], P1 = F.platform[k];
    platform.position.set(lerp(P0[0], P1[0], s), lerp(P0[1], P1[1], s), lerp(P0[2], P1[2], s));
    if (F.quat) {
      const q0 = new T.Quaternion(...F.quat[i]), q1 = new T.Quaternion(...F.quat[k]);
      platform.quaternion.copy(q0.slerp(q1, s));
    }
    for (let j = 0; j < p; j++) {
      const b0 = F.bases[i][j], b1 = F.bases[k][j];
      baseGroups[j].position.set(lerp(b0[0], b1[0], s), lerp(b0[1], b1[1], s), 0);
      baseGroups[j].rotation.z = lerp(b0[2], b1[2], s);
    }
    for (let c = 0; c < m; c++) {
      const e0 = F.exits[i][c], e1 = F.exits[k][c], a0 = F.anchors[i][c], a1 = F.anchors[k][c];
      tmpA.set(lerp(e0[0], e1[0], s), lerp(e0[1], e1[1], s), lerp(e0[2], e1[2], s));
      tmpB.set(lerp(a0[0], a1[0], s), lerp(a0[1], a1[1], s), lerp(a0[2], a1[2], s));
      tmpD.subVectors(tmpB, tmpA);
      const len = tmpD.length();
      const cyl = cables[c];
      cyl.position.addVectors(tmpA, tmpB).multiplyScalar(0.5);
      cyl.scale.set(1, Math.max(len, 1e-6), 1);
      if (len > 1e-9) cyl.quaternion.setFromUnitVectors(unitY, tmpD.divideScalar(len));
      cyl.material.color.copy(tensionColor(lerpN(F.tension[i][c], F.tension[k][c], s), c));
    }
    const mu = lerpN(F.margin[i], F.margin[k], s);
    const bind = F.binding ? S.binding_names[F.binding[s < 0.5 ? i : k]] : "";
    state.mu = mu; state.binding = bind;
    $("clock").textContent = `${axisName} ${current.toFixed(2)}${tUnit} / ${F.t[nF - 1].toFixed(2)}${tUnit}`;
    $("status").textContent = `margin mu ${mu === null ? "n/a" : mu.toFixed(3) + " N"} (min ${S.margin_min} N)` +
      (bind ? ` · binding: ${bind}` : "") + ` · ${S.samples} samples in the file, ${nF} display frames`;
    if (!dragging) $("slider").value = String(Math.round(1000 * (current - F.t[0]) / Math.max(F.t[nF - 1] - F.t[0], 1e-9)));
  }
  const state = { mu: null, binding: "" };
  function draw() {
    api.drawn += 1;
    api.drawnAt = performance.now();
    if (renderer) renderer.render(scene, camera);
    drawPlot();
  }

  // ---------- layout
  function resize() {
    const w = view.clientWidth, h = view.clientHeight;
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
    if (renderer) renderer.setSize(w, h, true);
    const pc = $("plot");
    const dpr = window.devicePixelRatio || 1;
    pc.width = Math.round(pc.clientWidth * dpr);
    pc.height = Math.round(pc.clientHeight * dpr);
    draw();
  }
  window.addEventListener("resize", resize);

  // ---------- margin plot (2-D canvas): curve coloured by binding constraint, margin_min, cursor
  const C = S.margin_curve;
  const bindColor = (b) => PALETTE[b % 10];
  const finite = C.mu.filter((v) => v !== null && isFinite(v));
  let ylo = Math.min(S.margin_min, ...finite), yhi = Math.max(S.margin_min, ...finite);
  if (!(yhi > ylo)) { ylo -= 1; yhi += 1; }
  const pad = 0.08 * (yhi - ylo); ylo -= pad; yhi += pad;
  const plotBox = { l: 62, r: 16, t: 22, b: 36 };
  function niceTicks(lo, hi, n) {
    const raw = (hi - lo) / n, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 2.5, 5, 10].map((f) => f * mag).find((s) => s >= raw) || raw;
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-12; v += step) out.push(+v.toFixed(10));
    return out;
  }
  // the axes and the curve are drawn once per size into an off-screen canvas; each frame
  // copies it and draws the cursor (thousands of strokes per frame would stall playback)
  let plotCache = null;
  function plotGeometry(W, H) {
    const L = plotBox.l, R = W - plotBox.r, Tp = plotBox.t, B = H - plotBox.b;
    const t0 = F.t[0], t1 = F.t[nF - 1] > t0 ? F.t[nF - 1] : t0 + 1;
    return { L, R, Tp, B, X: (t) => L + (R - L) * (t - t0) / (t1 - t0), Y: (v) => B - (B - Tp) * (v - ylo) / (yhi - ylo), t0, t1 };
  }
  function renderPlotBackground(pc, dpr) {
    const W = pc.width / dpr, H = pc.height / dpr;
    const off = document.createElement("canvas");
    off.width = pc.width; off.height = pc.height;
    const ctx = off.getContext("2d");
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const { L, R, Tp, B, X, Y, t0, t1 } = plotGeometry(W, H);
    ctx.strokeStyle = "#ccc"; ctx.fillStyle = "#333"; ctx.font = "11px sans-serif"; ctx.lineWidth = 1;
    ctx.textAlign = "right"; ctx.textBaseline = "middle";
    for (const v of niceTicks(ylo, yhi, 4)) { ctx.beginPath(); ctx.moveTo(L, Y(v)); ctx.lineTo(R, Y(v)); ctx.stroke(); ctx.fillText(String(v), L - 4, Y(v)); }
    ctx.textAlign = "center"; ctx.textBaseline = "top";
    for (const v of niceTicks(t0, t1, 8)) { ctx.beginPath(); ctx.moveTo(X(v), Tp); ctx.lineTo(X(v), B); ctx.stroke(); ctx.fillText(String(v), X(v), B + 3); }
    ctx.fillText(S.time_label, (L + R) / 2, B + 17);
    ctx.save(); ctx.translate(12, (Tp + B) / 2); ctx.rotate(-Math.PI / 2); ctx.textBaseline = "middle";
    ctx.fillText("capacity margin mu [N]", 0, 0); ctx.restore();
    ctx.textAlign = "left"; ctx.textBaseline = "top"; ctx.font = "bold 11px sans-serif";
    ctx.fillText("Capacity margin over " + (tUnit ? "time" : "the path's states") + " (colour: binding constraint)", L, 4);
    // the curve: one stroke per run of points with the same binding constraint
    ctx.lineWidth = 1.6;
    let k = 1;
    while (k < C.t.length) {
      if (C.mu[k - 1] === null || C.mu[k] === null) { k++; continue; }
      const b = C.binding ? C.binding[k] : -1;
      ctx.strokeStyle = b >= 0 ? bindColor(b) : "#1f77b4";
      ctx.beginPath(); ctx.moveTo(X(C.t[k - 1]), Y(C.mu[k - 1]));
      while (k < C.t.length && C.mu[k] !== null && (C.binding ? C.binding[k] : -1) === b) { ctx.lineTo(X(C.t[k]), Y(C.mu[k])); k++; }
      ctx.stroke();
    }
    ctx.strokeStyle = "#d62728"; ctx.setLineDash([6, 4]); ctx.lineWidth = 1.2;
    ctx.beginPath(); ctx.moveTo(L, Y(S.margin_min)); ctx.lineTo(R, Y(S.margin_min)); ctx.stroke(); ctx.setLineDash([]);
    ctx.strokeStyle = "#888"; ctx.lineWidth = 1; ctx.strokeRect(L, Tp, R - L, B - Tp);
    return off;
  }
  function drawPlot() {
    const pc = $("plot"), ctx = pc.getContext("2d");
    const dpr = window.devicePixelRatio || 1;
    if (!plotCache || plotCache.width !== pc.width || plotCache.height !== pc.height) plotCache = renderPlotBackground(pc, dpr);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, pc.width, pc.height);
    ctx.drawImage(plotCache, 0, 0);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const { Tp, B, X } = plotGeometry(pc.width / dpr, pc.height / dpr);
    ctx.strokeStyle = "#000"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(X(current), Tp); ctx.lineTo(X(current), B); ctx.stroke();
  }
  const pcv = $("plot");
  pcv.addEventListener("click", (ev) => {
    const r = pcv.getBoundingClientRect();
    const L = plotBox.l, R = r.width - plotBox.r;
    const frac = Math.min(1, Math.max(0, (ev.clientX - r.left - L) / (R - L)));
    api.setTime(F.t[0] + frac * (F.t[nF - 1] - F.t[0]));
  });

  // ---------- legend panel
  function legend() {
    const rows = [];
    const row = (sw, text) => rows.push(`<div class="row">${sw}<span>${text}</span></div>`);
    const sw = (css) => `<span class="sw" style="${css}"></span>`;
    rows.push("<h3>Cable tension</h3><div class='ramp'></div><div class='ends'><span>t_min (slack)</span><span>mid</span><span>t_max</span></div>");
    row(sw("background:#999"), "no tension distribution (TDA infeasible)");
    rows.push("<h3>Scene</h3>");
    rows.push("<div>bases: body, support polygon (outline on the floor), heading arrow; planned path in the base's colour</div>");
    S.bases.forEach((b, j) => row(sw(`background:${PALETTE[j % 10]};opacity:.6`), `base ${b.name} (${b.mobility})`));
    row(sw("background:#d62728"), "platform");
    row(sw("background:#111;height:2px"), "planned platform path");
    row(sw("background:#ffbf00"), "way-point (label: action, payload)");
    row(sw("background:#9aa0a8"), "obstacle");
    row(sw("background:#fff;border:1px dashed #666"), "floor bounds (grid 1 m)");
    rows.push("<h3>Margin plot</h3>");
    row(sw("background:#d62728;height:2px"), `margin_min ${S.margin_min} N`);
    row(sw("background:#000;height:2px;width:2px"), "current time");
    S.binding_names.forEach((n, b) => row(sw(`background:${bindColor(b)};height:3px`), n));
    rows.push(`<h3>Source</h3><div>${S.source}</div><div>${S.scenario}, robot ${S.robot}</div>`);
    rows.push("<h3>Camera</h3><div>drag: orbit · right-drag: pan · wheel: zoom</div>");
    $("legend").innerHTML = rows.join("");
  }

  // ---------- playback
  let playing = false, speed = 1, last = null, dragging = false;
  const sel = $("speed");
  speed = parseFloat(sel.value) || 1;
  sel.addEventListener("change", () => { speed = parseFloat(sel.value) || 1; });
  const btn = $("play");
  function setPlaying(on) {
    playing = on;
    btn.innerHTML = on ? "&#10074;&#10074; pause" : "&#9654; play";
    last = null;
    if (on && current >= F.t[nF - 1]) apply(F.t[0]);
    if (on) requestAnimationFrame(tick);
  }
  btn.addEventListener("click", () => setPlaying(!playing));
  document.addEventListener("keydown", (ev) => { if (ev.code === "Space" && ev.target.tagName !== "SELECT") { ev.preventDefault(); setPlaying(!playing); } });
  const sl = $("slider");
  sl.addEventListener("input", () => { dragging = true; apply(F.t[0] + (+sl.value / 1000) * (F.t[nF - 1] - F.t[0])); draw(); });
  sl.addEventListener("change", () => { dragging = false; });
  function tick(now) {
    if (!playing) return;
    if (last !== null) {
      apply(current + speed * (now - last) / 1000);
      if (current >= F.t[nF - 1]) setPlaying(false);
    }
    last = now;
    draw();
    if (playing) requestAnimationFrame(tick);
  }

  const api = {
    duration: S.duration, t0: F.t[0], frames: nF, samples: S.samples, webgl: !!renderer,
    setTime(t) { setPlaying(false); apply(t); draw(); return current; },
    time: () => current, play: () => setPlaying(true), pause: () => setPlaying(false),
    isPlaying: () => playing, margin: () => state.mu, binding: () => state.binding,
    ready: false, drawn: 0, drawnAt: 0,
  };
  window.mcdprViewer = api;
  marks.built = performance.now();
  legend();
  apply(F.t[0]);
  resize();
  if (renderer) renderer.getContext().finish();
  marks.drawn = performance.now();
  api.marks = marks;
  api.ready = true;
})();
