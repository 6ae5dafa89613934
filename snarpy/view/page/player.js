// The snarpy run player: draws a run's world, robot, range readings, trail, collisions
// and the higher brain's timeline from the run-data block (replay) or from the server's
// event stream as the run goes (live). The data format is in snarpy/view/replay.py.
"use strict";
(function () {
  const block = (id) => JSON.parse(document.getElementById(id).textContent);
  const RUN = Object.assign(block("run-data"), block("run-extra"));
  const LIVE = document.body.dataset.mode === "live";
  const $ = (id) => document.getElementById(id);
  const PALETTE = ["#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b",
                   "#e377c2", "#bcbd22", "#7f7f7f", "#d62728"];
  const ACT = 0, BELIEVED = 1, DISBELIEVED = 2;
  const COLUMNS = ["t", "x", "y", "h", "stall", "collisions", "r"];

  const beams = RUN.robot.beams;
  const frames = RUN.frames || {};
  for (const c of COLUMNS) frames[c] = frames[c] || [];
  let brained = Boolean(RUN.timeline);  // a higher brain: a two-process run
  const timeline = RUN.timeline || { labels: [], events: [], acts: 0 };
  const contacts = RUN.contacts || [];
  const state = { i: 0, t: 0, playing: false, speed: 4, follow: LIVE, mind: null,
                  ended: !LIVE, frameMs: 100 };
  window.snarpyPlayer = state;  // what the browser tests read

  // -- frames -----------------------------------------------------------------------
  const count = () => frames.t.length;
  function frameAt(tMs) {  // the last frame at or before tMs
    const t = frames.t;
    let lo = 0, hi = t.length - 1;
    if (hi < 0) return -1;
    if (tMs <= t[0]) return 0;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (t[mid] <= tMs) lo = mid; else hi = mid - 1;
    }
    return lo;
  }
  function pose(i) {
    return { x: frames.x[i] / 1000, y: frames.y[i] / 1000, h: frames.h[i] / 10 };
  }

  // -- the view of the world ----------------------------------------------------------
  const canvas = $("world"), ctx = canvas.getContext("2d");
  let view = null;
  function fitView() {
    let [x0, x1, y0, y1] = RUN.world.bounds;
    for (let i = 0; i < count(); i += 1) {
      const x = frames.x[i] / 1000, y = frames.y[i] / 1000;
      if (x - 0.5 < x0) x0 = x - 0.5;
      if (x + 0.5 > x1) x1 = x + 0.5;
      if (y - 0.5 < y0) y0 = y - 0.5;
      if (y + 0.5 > y1) y1 = y + 0.5;
    }
    const scale = Math.min(canvas.width / (x1 - x0), canvas.height / (y1 - y0));
    const ox = (canvas.width - scale * (x1 - x0)) / 2, oy = (canvas.height - scale * (y1 - y0)) / 2;
    view = { x0, x1, y0, y1, scale, ox, oy };
  }
  const X = (x) => view.ox + (x - view.x0) * view.scale;
  const Y = (y) => canvas.height - view.oy - (y - view.y0) * view.scale;
  function outside(p) {
    return p.x < view.x0 || p.x > view.x1 || p.y < view.y0 || p.y > view.y1;
  }

  function drawObstacles() {
    for (const o of RUN.world.obstacles) {
      ctx.beginPath();
      o.points.forEach(([x, y], k) => (k ? ctx.lineTo(X(x), Y(y)) : ctx.moveTo(X(x), Y(y))));
      ctx.closePath();
      ctx.fillStyle = o.colour;
      ctx.fill();
      ctx.strokeStyle = "#333";
      ctx.lineWidth = 0.5;
      ctx.stroke();
    }
  }
  function drawTrail(i) {
    if (i < 1) return;
    ctx.beginPath();
    ctx.moveTo(X(frames.x[0] / 1000), Y(frames.y[0] / 1000));
    for (let k = 1; k <= i; k += 1) ctx.lineTo(X(frames.x[k] / 1000), Y(frames.y[k] / 1000));
    ctx.strokeStyle = "rgba(31, 95, 191, 0.8)";
    ctx.lineWidth = 1.2;
    ctx.stroke();
  }
  function drawContacts(tMs) {
    ctx.strokeStyle = "#e00";
    ctx.lineWidth = 2;
    for (const [t, x, y] of contacts) {
      if (t * 1000 > tMs) break;
      const u = X(x), v = Y(y);
      ctx.beginPath();
      ctx.moveTo(u - 5, v - 5); ctx.lineTo(u + 5, v + 5);
      ctx.moveTo(u - 5, v + 5); ctx.lineTo(u + 5, v - 5);
      ctx.stroke();
    }
  }
  function onRobot(p, bx, by) {  // a point of the robot's frame in the world
    const a = p.h * Math.PI / 180, c = Math.cos(a), s = Math.sin(a);
    return [p.x + c * bx - s * by, p.y + s * bx + c * by];
  }
  function drawRanges(i, p) {
    const n = beams.length;
    beams.forEach(([bx, by, heading, cone, maxRange], k) => {
      const r = frames.r[i * n + k] / 100;
      if (r < 0) return;  // not read by the brain in this tick
      const [sx, sy] = onRobot(p, bx, by);
      const a = -(p.h + heading) * Math.PI / 180, half = Math.max(cone, 2) * Math.PI / 360;
      const hit = r < maxRange * 0.99;
      ctx.beginPath();
      ctx.moveTo(X(sx), Y(sy));
      ctx.arc(X(sx), Y(sy), r * view.scale, a - half, a + half);
      ctx.closePath();
      ctx.fillStyle = hit ? "rgba(230, 126, 34, 0.28)" : "rgba(120, 120, 120, 0.08)";
      ctx.fill();
      if (hit) {
        ctx.strokeStyle = "rgba(211, 84, 0, 0.9)";
        ctx.lineWidth = 1.5;
        ctx.beginPath();
        ctx.arc(X(sx), Y(sy), r * view.scale, a - half, a + half);
        ctx.stroke();
      }
    });
  }
  function drawRobot(i, p) {
    const [x0, x1, y0, y1] = RUN.robot.footprint;
    const corners = [[x1, y1], [x0, y1], [x0, y0], [x1, y0]].map(([bx, by]) => onRobot(p, bx, by));
    ctx.beginPath();
    corners.forEach(([x, y], k) => (k ? ctx.lineTo(X(x), Y(y)) : ctx.moveTo(X(x), Y(y))));
    ctx.closePath();
    ctx.fillStyle = frames.stall[i] ? "#e74c3c" : "#2f6fd0";
    ctx.fill();
    ctx.strokeStyle = "#123";
    ctx.lineWidth = 1;
    ctx.stroke();
    const [hx, hy] = onRobot(p, x1 + 0.15, 0);
    ctx.beginPath();
    ctx.moveTo(X(p.x), Y(p.y));
    ctx.lineTo(X(hx), Y(hy));
    ctx.strokeStyle = "#fff";
    ctx.lineWidth = 2;
    ctx.stroke();
  }
  function drawWorld() {
    if (!view) fitView();
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    drawObstacles();
    const i = state.i;
    if (i < 0 || i >= count()) return;
    const p = pose(i);
    if (outside(p)) { fitView(); }
    drawTrail(i);
    drawContacts(frames.t[i]);
    drawRanges(i, p);
    drawRobot(i, p);
  }

  // -- the timeline -----------------------------------------------------------------
  // an act and the belief that names it share a colour: straight and shouldgo(straight)
  const colourKeys = new Map();
  function colour(label) {
    const text = timeline.labels[label] || "";
    const inner = /\(([^()]*)\)$/.exec(text);
    const key = inner ? inner[1] : text;
    if (!colourKeys.has(key)) colourKeys.set(key, PALETTE[colourKeys.size % PALETTE.length]);
    return colourKeys.get(key);
  }
  const tl = $("timeline"), tctx = tl.getContext("2d");
  const ROWS = { act: [14, 26], belief: [48, 20], contact: [76, 12] };
  function span() {
    const end = count() ? frames.t[count() - 1] : 0;
    const last = timeline.events.length ? timeline.events[timeline.events.length - 1][0] : 0;
    return Math.max(end, last, 1);
  }
  const tx = (tMs) => 4 + (tl.width - 8) * tMs / span();
  function drawTimeline() {
    tctx.clearRect(0, 0, tl.width, tl.height);
    tctx.fillStyle = "#555";
    tctx.font = "10px sans-serif";
    tctx.fillText("acts", 4, 10); tctx.fillText("beliefs", 4, 45); tctx.fillText("collisions", 4, 73);
    for (const [t, kind, label] of timeline.events) {
      if (kind === DISBELIEVED) continue;
      const [y, h] = kind === ACT ? ROWS.act : ROWS.belief;
      tctx.fillStyle = colour(label);
      tctx.fillRect(tx(t), y, 1, h);
    }
    tctx.fillStyle = "#555";
    tctx.textAlign = "right";
    tctx.fillText(`${(span() / 1000).toFixed(0)} s`, tl.width - 4, tl.height - 2);
    tctx.textAlign = "left";
    tctx.fillStyle = "#e00";
    for (const [t] of contacts) tctx.fillRect(tx(t * 1000) - 1, ROWS.contact[0], 3, ROWS.contact[1]);
    const now = count() ? frames.t[Math.max(state.i, 0)] : 0;
    tctx.fillStyle = "#000";
    tctx.fillRect(tx(now) - 0.5, 0, 2, tl.height);
  }
  function seekTimeline(event) {
    const box = tl.getBoundingClientRect();
    const u = (event.clientX - box.left) * tl.width / box.width;
    const tMs = Math.max(0, Math.min(1, (u - 4) / (tl.width - 8))) * span();
    state.follow = false;
    seek(frameAt(tMs));
  }

  // -- what the agent believed, and did, at a time ----------------------------------
  function mindAt(tMs) {
    if (LIVE && state.follow && state.mind) return state.mind;
    const beliefs = new Map();
    let doing = null;
    for (const [t, kind, label] of timeline.events) {
      if (t > tMs) break;
      const text = timeline.labels[label];
      if (kind === ACT) doing = text;
      else if (kind === BELIEVED) beliefs.set(text, true);
      else beliefs.delete(text);
    }
    return { beliefs: [...beliefs.keys()], doing };
  }
  function showPanel() {
    const i = state.i;
    if (i < 0 || i >= count()) return;
    const p = pose(i), end = frames.t[count() - 1] / 1000;
    $("time").textContent = `${(frames.t[i] / 1000).toFixed(1)} / ${end.toFixed(1)} s` +
      (state.ended ? "" : " (running)");
    $("pose").textContent = `x ${p.x.toFixed(3)} m, y ${p.y.toFixed(3)} m, heading ${p.h.toFixed(1)}\u00b0`;
    $("collisions").textContent = `${frames.collisions[i]}${frames.stall[i] ? " (touching)" : ""}`;
    const n = beams.length;
    let near = Infinity;  // of the readings the brain made in this tick (-1: not read)
    for (let k = 0; k < n; k += 1) {
      const r = frames.r[i * n + k];
      if (r >= 0) near = Math.min(near, r / 100);
    }
    $("nearest").textContent = near < Infinity ? `${near.toFixed(2)} m` : "-";
    const mind = mindAt(frames.t[i]);
    $("act").textContent = mind.doing || "-";
    $("beliefs").textContent = mind.beliefs.length ? mind.beliefs.join("\n") : "-";
  }
  function showCounts() {
    const shown = timeline.events.filter((e) => e[1] === ACT).length;
    const extra = shown < timeline.acts ? ` (showing ${shown} of ${timeline.acts})` : "";
    $("act-count").textContent = brained ? `${shown} primitive acts${extra}`
      : RUN.unseen || "no higher brain: a one-process brain";
    $("act-count").dataset.acts = String(shown);
    const seen = new Map();
    for (const [, kind, label] of timeline.events) {
      if (kind !== DISBELIEVED) seen.set(label, (seen.get(label) || 0) + 1);
    }
    $("legend").innerHTML = "";
    for (const [label, n] of seen) {
      const item = document.createElement("span");
      const swatch = document.createElement("i");
      swatch.style.background = colour(label);
      item.append(swatch, `${timeline.labels[label]} ${n}`);
      $("legend").append(item);
    }
    const stride = frames.stride && frames.stride > 1 ? `, every ${frames.stride}th tick kept` : "";
    $("status").textContent = `${count()} frames${stride}, ${contacts.length} collisions`;
  }

  // -- playing ----------------------------------------------------------------------
  function render() {
    $("scrub").max = String(Math.max(count() - 1, 0));
    $("scrub").value = String(Math.max(state.i, 0));
    $("play").textContent = state.playing ? "pause" : "play";
    $("follow").classList.toggle("on", state.follow);
    drawWorld();
    drawTimeline();
    showPanel();
  }
  function seek(i) {
    state.i = Math.max(0, Math.min(count() - 1, i));
    state.t = count() ? frames.t[state.i] : 0;
    render();
  }
  let wallBefore = null;
  function animate(now) {
    if (state.playing && count()) {
      if (wallBefore !== null) state.t += (now - wallBefore) * state.speed;
      const i = frameAt(state.t);
      if (i >= count() - 1 && state.ended) state.playing = false;
      if (i !== state.i || !state.playing) { state.i = i; render(); }
    }
    wallBefore = now;
    requestAnimationFrame(animate);
  }
  function play() {
    if (!count()) return;
    if (!state.playing && state.i >= count() - 1) seek(0);
    state.playing = !state.playing;
    state.follow = false;
    state.t = frames.t[state.i];
    render();
  }
  function step(by) { state.playing = false; state.follow = false; seek(state.i + by); }

  $("play").addEventListener("click", play);
  $("back").addEventListener("click", () => step(-1));
  $("forward").addEventListener("click", () => step(1));
  $("first").addEventListener("click", () => step(-count()));
  $("last").addEventListener("click", () => step(count()));
  $("speed").addEventListener("change", (e) => { state.speed = Number(e.target.value); });
  $("scrub").addEventListener("input", (e) => {
    state.playing = false;
    state.follow = false;
    seek(Number(e.target.value));
  });
  $("follow").addEventListener("click", () => {
    state.follow = true; state.playing = false; seek(count() - 1);
  });
  tl.addEventListener("click", seekTimeline);
  document.addEventListener("keydown", (e) => {
    if (e.target.tagName === "SELECT" || e.target.tagName === "INPUT") return;
    const keys = { " ": play, ArrowLeft: () => step(-1), ArrowRight: () => step(1),
                   Home: () => step(-count()), End: () => step(count()) };
    if (keys[e.key]) { e.preventDefault(); keys[e.key](); }
  });
  state.speed = Number($("speed").value);

  // -- live: the server's event stream ------------------------------------------------
  function receive(message) {
    if (message.frames) {
      for (const c of COLUMNS) for (const v of message.frames[c]) frames[c].push(v);
    }
    if (message.contacts) contacts.push(...message.contacts);
    if (message.labels) timeline.labels = message.labels;
    if (message.events) timeline.events.push(...message.events);
    if (message.acts !== undefined) { timeline.acts = message.acts; brained = true; }
    if (message.mind) state.mind = message.mind;
    if (message.ended) state.ended = true;
    if (message.frames && message.frames.t.length) view = null;  // refit to the trail
    showCounts();
    if (state.follow) seek(count() - 1); else render();
  }
  if (LIVE) {
    const source = new EventSource("events");
    source.onmessage = (e) => receive(JSON.parse(e.data));
    source.addEventListener("end", () => source.close());
  }
  showCounts();
  seek(LIVE ? count() - 1 : 0);
  requestAnimationFrame(animate);
})();
