// cpgdraw's page: sketch (pointer events: mouse, touch, pen) or upload a figure, send it to POST /api/drawings,
// and show the drawing live from its server-sent events. No build step, no framework.
"use strict";

const PX_PER_MM = 8;      // the sketch is sent at the resolution perception rectifies the sheet at
const PEN_MM = 1.2;       // the width of a drawn line (as perception.patterns renders figures)
const $ = (id) => document.getElementById(id);

const state = { strokes: [], current: null, file: null, job: null, events: null, t0: 0, seen: null };

function sheetMm() { return $("sheet").value.split(",").map(Number); }

function sizeCanvases() {
  const [w, h] = sheetMm();
  for (const c of [$("sketch"), $("live")]) { c.width = w * PX_PER_MM; c.height = h * PX_PER_MM; }
  redrawSketch();
  clearLive();
}

// -- the sketch -------------------------------------------------------------------------------------------

function redrawSketch() {
  const c = $("sketch"), ctx = c.getContext("2d");
  ctx.fillStyle = "#fff";
  ctx.fillRect(0, 0, c.width, c.height);
  ctx.strokeStyle = "#000";
  ctx.lineWidth = PEN_MM * PX_PER_MM;
  ctx.lineCap = ctx.lineJoin = "round";
  for (const s of state.strokes.concat(state.current ? [state.current] : [])) {
    ctx.beginPath();
    s.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
    if (s.length === 1) ctx.lineTo(s[0][0] + 0.1, s[0][1]);
    ctx.stroke();
  }
}

function canvasPoint(c, e) {
  const r = c.getBoundingClientRect();
  return [(e.clientX - r.left) * (c.width / r.width), (e.clientY - r.top) * (c.height / r.height)];
}

function sketching() {
  const c = $("sketch");
  c.addEventListener("pointerdown", (e) => {
    if (state.file) return;
    c.setPointerCapture(e.pointerId);
    state.current = [canvasPoint(c, e)];
    redrawSketch();
    e.preventDefault();
  });
  c.addEventListener("pointermove", (e) => {
    if (!state.current) return;
    const events = e.getCoalescedEvents ? e.getCoalescedEvents() : [e];
    for (const ev of events.length ? events : [e]) state.current.push(canvasPoint(c, ev));
    redrawSketch();
  });
  const end = () => {
    if (!state.current) return;
    state.strokes.push(state.current);
    state.current = null;
    redrawSketch();
  };
  c.addEventListener("pointerup", end);
  c.addEventListener("pointercancel", end);
  $("undo").onclick = () => { state.strokes.pop(); redrawSketch(); };
  $("clear").onclick = () => { state.strokes = []; setFile(null); redrawSketch(); };
  $("upload").onchange = (e) => setFile(e.target.files[0] || null);
}

function setFile(file) {
  state.file = file;
  const img = $("upload-preview");
  if (img.src) URL.revokeObjectURL(img.src);
  img.hidden = !file;
  if (file) img.src = URL.createObjectURL(file); else { img.removeAttribute("src"); $("upload").value = ""; }
}

// -- sending it -------------------------------------------------------------------------------------------

function showError(message) {
  $("error").textContent = message || "";
  $("error").hidden = !message;
}

async function figureBlob() {
  const text = $("text").value.trim();
  if (text) return [new Blob([text], { type: "text/plain" }), "text.txt", "text"];
  if (state.file) return [state.file, state.file.name];
  if (!state.strokes.length) throw new Error("sketch a figure first, or upload one");
  const blob = await new Promise((ok) => $("sketch").toBlob(ok, "image/png"));
  return [blob, "sketch.png"];
}

async function draw() {
  showError(null);
  let figure;
  try { figure = await figureBlob(); } catch (e) { showError(e.message); return; }
  const form = new FormData();
  form.append("image", figure[0], figure[1]);
  form.append("sheet_mm", $("sheet").value);
  form.append("curves", $("curves").value);
  form.append("controller", $("controller").value);
  if (figure[2] === "text") { form.append("kind", "text"); form.append("font", $("font").value); }
  state.t0 = performance.now();
  $("draw").disabled = true;
  $("status").textContent = "sending the figure…";
  let reply;
  try {
    const r = await fetch("/api/drawings", { method: "POST", body: form });
    reply = await r.json();
    if (!r.ok) throw new Error(reply.error || `the server answered ${r.status}`);
  } catch (e) {
    showError(e.message);
    $("status").textContent = "not drawn.";
    $("draw").disabled = false;
    return;
  }
  watch(reply.id);
}

// -- watching it ------------------------------------------------------------------------------------------

function clearLive() {
  const c = $("live"), ctx = c.getContext("2d");
  ctx.fillStyle = "#fff";
  ctx.fillRect(0, 0, c.width, c.height);
  c.dataset.strokes = "0";
}

function toPx([x, y]) {  // sheet mm (x right, y away from the robot) -> canvas px (y down)
  const [, h] = state.seen || sheetMm();
  return [x * PX_PER_MM, (h - y) * PX_PER_MM];
}

function drawPerceived(data) {
  const ctx = $("live").getContext("2d");
  ctx.strokeStyle = "rgba(40, 110, 220, 0.55)";
  ctx.lineWidth = 2.0 * PX_PER_MM;
  ctx.lineCap = "round";
  for (const ln of data.lines) {
    ctx.beginPath(); ctx.moveTo(...toPx(ln.start_mm)); ctx.lineTo(...toPx(ln.end_mm)); ctx.stroke();
  }
  for (const a of data.arcs) {
    const [cx, cy] = toPx(a.centre_mm), s = -a.start_deg * Math.PI / 180, e = -(a.start_deg + a.sweep_deg) * Math.PI / 180;
    ctx.beginPath(); ctx.arc(cx, cy, a.radius_mm * PX_PER_MM, s, e, a.sweep_deg > 0); ctx.stroke();
  }
}

function drawInk(data) {
  const c = $("live"), ctx = c.getContext("2d");
  ctx.strokeStyle = "#111";
  ctx.lineWidth = 0.8 * PX_PER_MM;
  ctx.lineCap = ctx.lineJoin = "round";
  ctx.beginPath();
  if (data.ordered) {  // the simulated pen's trace, in time order
    data.trace_mm.forEach((p, i) => (i ? ctx.lineTo(...toPx(p)) : ctx.moveTo(...toPx(p))));
    ctx.stroke();
  } else {  // what a real robot's camera saw: pixels in no order
    ctx.fillStyle = "#111";
    data.trace_mm.forEach((p) => { const [x, y] = toPx(p); ctx.fillRect(x - 1, y - 1, 2, 2); });
  }
  c.dataset.strokes = String(Number(c.dataset.strokes) + 1);
}

function seconds(ms) { return (ms / 1000).toFixed(1); }

function watch(id) {
  state.job = id;
  state.seen = sheetMm();
  clearLive();
  $("result-panel").hidden = true;
  $("frame").hidden = true;
  $("timing").textContent = "";
  $("cancel").disabled = false;
  $("progress").value = 0;
  $("status").textContent = "queued…";
  const es = new EventSource(`/api/drawings/${id}/events`);
  state.events = es;
  const on = (name, f) => es.addEventListener(name, (m) => f(JSON.parse(m.data)));
  on("running", () => { $("status").textContent = "looking at the figure…"; });
  on("perceived", (d) => {
    drawPerceived(d);
    $("status").textContent = `saw ${d.lines.length} lines and ${d.arcs.length} arcs: drawing…`;
  });
  on("stroke", (d) => {
    drawInk(d);
    $("progress").value = d.progress;
    $("status").textContent = `drawing: ${d.done} of ${d.of} lines and arcs`;
    const t = $("timing");
    if (!t.dataset.firstStrokeS) {
      t.dataset.firstStrokeS = seconds(performance.now() - state.t0);
      t.textContent = `first stroke on screen ${t.dataset.firstStrokeS} s after Draw`;
    }
  });
  on("message", (d) => { $("status").textContent = d.text; });
  on("frame", (d) => { $("frame").src = `data:image/jpeg;base64,${d.jpeg}`; $("frame").hidden = false; });
  const end = (summary) => {
    es.close();
    $("cancel").disabled = true;
    $("draw").disabled = false;
    const t = $("timing");
    t.dataset.finishedS = seconds(performance.now() - state.t0);
    t.textContent = (t.dataset.firstStrokeS ? `first stroke on screen ${t.dataset.firstStrokeS} s, ` : "") +
      `finished ${t.dataset.finishedS} s after Draw`;
    loadGallery();
    return summary;
  };
  on("done", (s) => { end(s); $("progress").value = 1; $("status").textContent = "drawn."; showResult(s); });
  on("failed", (s) => { end(s); $("status").textContent = "not drawn."; showError(s.error); });
  on("cancelled", (s) => { end(s); $("status").textContent = "cancelled and deleted."; });
}

async function cancel() {
  if (!state.job) return;
  const r = await fetch(`/api/drawings/${state.job}`, { method: "DELETE" });
  if (!r.ok) { showError((await r.json()).error); return; }
  // DELETE removes the drawing with its upload: at once if it waited, once it has stopped if it was drawn
  const { status } = await r.json();
  $("status").textContent = status === "deleted" ? "cancelled and deleted." : "cancelling, then deleting…";
}

// -- the result and the gallery ---------------------------------------------------------------------------

function fileUrl(s, name) { return `/api/drawings/${s.id}/files/${name}`; }

function showResult(s) {
  const m = s.metrics || {};
  const mm = (v) => (v === undefined || v === null ? "–" : `${v.toFixed(2)} mm`);
  $("metric-coverage").textContent = m.coverage !== undefined ? m.coverage.toFixed(3) : "–";
  $("metric-precision").textContent = m.precision !== undefined ? m.precision.toFixed(3) : "–";
  $("metric-chamfer").textContent = mm(m.chamfer_mm);
  $("metric-p95").textContent = `${mm(m.p95_mm)} / ${mm(m.max_mm)}`;
  $("warnings").replaceChildren(...(s.warnings || []).map((w) => Object.assign(document.createElement("li"), { textContent: w })));
  $("notes").replaceChildren(...(s.notes || []).map((w) => Object.assign(document.createElement("li"), { textContent: w })));
  const has = (n) => s.files.includes(n);
  $("video").hidden = !has("drawing.mp4");
  if (has("drawing.mp4")) $("video").src = fileUrl(s, "drawing.mp4");
  $("compare").hidden = !has("compare.png");
  if (has("compare.png")) $("compare").src = fileUrl(s, "compare.png");
  $("result-json").href = fileUrl(s, "result.json");
  $("files").replaceChildren(...s.files.filter((n) => n !== "result.json").flatMap((n, i) => [
    ...(i ? [document.createTextNode(" ")] : []), Object.assign(document.createElement("a"), { href: fileUrl(s, n), textContent: n })]));
  $("result-panel").hidden = false;
}

async function loadGallery() {
  const r = await fetch("/api/drawings");
  if (!r.ok) return;
  const { drawings } = await r.json();
  $("gallery").replaceChildren(...drawings.map((s) => {
    const card = document.createElement("div");
    card.className = "card";
    const pic = ["final.png", "compare.png", "figure.png"].find((n) => s.files.includes(n));
    if (pic) card.append(Object.assign(document.createElement("img"), { src: fileUrl(s, pic), alt: s.id, loading: "lazy" }));
    const cov = s.metrics && s.metrics.coverage !== undefined ? `, coverage ${s.metrics.coverage.toFixed(2)}` : "";
    card.append(`${s.id.slice(9, 15).replace(/(..)(..)(..)/, "$1:$2:$3")} ${s.status}${cov}`);
    if (s.status === "done") card.onclick = () => showResult(s);
    return card;
  }));
}

async function start() {
  sketching();
  $("sheet").onchange = () => { state.strokes = []; sizeCanvases(); };
  $("draw").onclick = draw;
  $("cancel").onclick = cancel;
  sizeCanvases();
  try {
    const info = await (await fetch("/api/info")).json();
    $("robot").textContent = info.robot;
    for (const name of info.fonts || []) {  // the Hershey fonts a text can be written in (cpgdraw write --font)
      if (name !== "futural") $("font").append(new Option(name, name));
    }
  } catch (e) { /* the page still works without it */ }
  loadGallery();
  document.body.dataset.ready = "1";
}

start();
