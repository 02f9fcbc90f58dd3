// planexec run viewer: the replay page and the live view (the same page, fed by server-sent
// events). Everything is worked out from the trace records in DATA.records: the state at
// the chosen record is a replay of the records up to it. No framework, no network.
"use strict";

const DATA = JSON.parse(document.getElementById("data").textContent);
const REC = DATA.records;
const INCH = 0.0254;
const $ = (id) => document.getElementById(id);
const SVGNS = "http://www.w3.org/2000/svg";

// ------------------------------------------------------------------ small helpers
function esc(s) {
  return String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c]));
}
function fmt(v, digits) {
  if (v === null || v === undefined) return "—";
  if (typeof v === "number") return Number.isInteger(v) ? String(v) : v.toFixed(digits === undefined ? 4 : digits);
  if (typeof v === "boolean") return v ? "yes" : "no";
  if (Array.isArray(v)) return "[" + v.map((x) => fmt(x, digits)).join(", ") + "]";
  if (typeof v === "object") return "{" + Object.entries(v).map(([k, x]) => k + ": " + fmt(x, digits)).join(", ") + "}";
  return String(v);
}
function inch(m) { return m === null || m === undefined ? "—" : (m / INCH).toFixed(3); }
function pose(p) {
  if (!p) return "—";
  return "(" + inch(p.x) + ", " + inch(p.y) + ", " + inch(p.z) + ") in, yaw " + (p.yaw * 180 / Math.PI).toFixed(1) + "°";
}
function el(tag, attrs, text) {
  const e = document.createElementNS(SVGNS, tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}
function shortSrc(where) {
  if (!where) return "";
  const parts = String(where).split("/");
  const last = parts[parts.length - 1];
  const m = last.match(/^(.*?):(\d+)(?::\d+)?$/);
  return m ? m[1] + ":" + m[2] : last;
}
function clone(v) { return v === undefined ? undefined : JSON.parse(JSON.stringify(v)); }

// ------------------------------------------------------------------ the plan tree
const nodes = new Map();   // step path -> node
const alias = new Map();   // a plan frame's path (".../grasp/GRASP") -> the call node's path
let root = null;

function addNode(n, parent) {
  n.children = n.children || [];
  n.parent = parent ? parent.id : null;
  nodes.set(n.id, n);
  for (const c of n.children) addNode(c, n);
  return n;
}
function resolve(path) {
  if (nodes.has(path)) return nodes.get(path);
  if (alias.has(path)) return nodes.get(alias.get(path));
  return null;
}
function ensureNode(path, rec) {
  const have = resolve(path);
  if (have) return have;
  const cut = path.lastIndexOf("/");
  if (cut < 0) {  // a top plan the tree does not know
    const n = addNode({ id: path, name: path, kind: "plan", label: "", children: [] }, null);
    if (!root) root = n;
    return n;
  }
  const parentPath = path.slice(0, cut);
  const name = path.slice(cut + 1);
  let parent = resolve(parentPath);
  if (!parent) {
    const grand = parentPath.lastIndexOf("/") >= 0 ? resolve(parentPath.slice(0, parentPath.lastIndexOf("/"))) : null;
    if (grand && grand.kind === "call") {  // the called plan's frame: its steps hang on the call
      alias.set(parentPath, grand.id);
      parent = grand;
    } else {
      parent = ensureNode(parentPath, null);
    }
  }
  const n = { id: path, name: name, kind: "step", label: "", children: [], dynamic: true };
  if (rec) {
    if (rec.kind === "recover") { n.kind = "recovery"; n.label = "recovery plan"; n.where = rec.source; n.src = shortSrc(rec.source); }
    else if (rec.skill) { n.kind = "skill"; n.label = rec.skill; }
    else if (rec.plan) { n.kind = "call"; n.label = "plan " + rec.plan; }
    else if (rec.loop) { n.kind = "loop"; n.label = "until " + rec.loop + " (max " + rec.max + ")"; }
    if (rec.src) { n.where = rec.src; n.src = shortSrc(rec.src); }
  } else {
    n.kind = "frame"; n.label = "plan";
  }
  parent.children.push(n);
  addNode(n, parent);
  return n;
}
function noteForTree(r) {
  if (r.kind === "run_start" && !root) ensureNode(r.plan, null);
  else if (r.kind === "step_start" || r.kind === "step_skipped") ensureNode(r.step, r);
  else if (r.kind === "recover") ensureNode(r.step + "/" + r.plan, r);
}
if (DATA.tree) root = addNode(DATA.tree, null);
for (const r of REC) noteForTree(r);

// ------------------------------------------------------------------ the state at record i
function applyDiff(state, field, value) {
  const keys = field.split(".");
  let at = state;
  for (let k = 0; k < keys.length - 1; k++) {
    if (at[keys[k]] === undefined || at[keys[k]] === null) at[keys[k]] = {};
    at = at[keys[k]];
  }
  const last = keys[keys.length - 1];
  if (value === null && keys[0] === "objects" && keys.length === 2) delete at[last];
  else at[last] = clone(value);
}

function stateAt(i) {
  const s = {
    status: new Map(), failedOnce: new Set(), stack: [], lastSkill: null, world: null,
    worldStart: null, worldRecs: [], failures: [], faults: [], frame: null, views: [],
    truth: null, sizes: null, handBelieved: null, opening: null, end: null, time: 0,
    skipped: new Set(), failing: null,
    window: 0,
  };
  for (let k = 0; k <= i && k < REC.length; k++) {
    const r = REC[k];
    s.time = r.t;
    switch (r.kind) {
      case "run_start": s.start = r; s.status.set(r.plan, "running"); break;
      case "world_start": s.world = clone(r.state); s.worldStart = r.state; break;
      case "step_start": {
        s.status.set(r.step, "running");
        s.failing = null;
        s.stack.push({ path: r.step, rec: r, at: k });
        if (r.skill) s.lastSkill = { path: r.step, start: r, end: null, at: k };
        break;
      }
      case "step_end": {
        const failed = r.outcome === "failed";
        if (failed) s.failedOnce.add(r.step);
        s.status.set(r.step, failed ? "failed" : (s.failedOnce.has(r.step) ? "recovered" : "ok"));
        for (let j = s.stack.length - 1; j >= 0; j--) {
          if (s.stack[j].path === r.step) {
            if (failed && s.stack[j].rec.skill) s.failing = s.stack[j];  // until decided and acted on
            s.stack.splice(j);
            break;
          }
        }
        if (s.lastSkill && s.lastSkill.path === r.step) s.lastSkill.end = r;
        break;
      }
      case "failure":
        s.failedOnce.add(r.step);
        s.failures.push({ rec: r, at: k, decision: null });
        break;
      case "decision": {
        const f = [...s.failures].reverse().find((x) => x.decision === null);
        if (f) f.decision = r;
        break;
      }
      case "recover": {
        const f = [...s.failures].reverse().find((x) => x.decision && x.decision.step === r.step);
        if (f) f.recover = r;
        s.status.set(r.step + "/" + r.plan, "running");
        break;
      }
      case "world":
        if (s.world) for (const op of r.ops) for (const d of op.diff) applyDiff(s.world, d.field, d.new);
        s.worldRecs.push({ rec: r, at: k });
        break;
      case "fault": s.faults.push(r); break;
      case "truth":
        s.truth = r;
        if (r.sizes) s.sizes = r.sizes;
        break;
      case "frame": s.frame = r; s.views = []; break;
      case "hardware":
        if (r.part === "camera" && r.command === "read_window") {
          s.window += 1;
          s.views.push({ kind: "window", rec: r, n: s.window });
        } else if (r.part === "arm" && r.result) {
          const p = r.result.pose || (r.command === "hand_pose" ? r.result : null);
          if (p && p.x !== undefined) s.handBelieved = p;
        } else if (r.part === "hand" && r.result !== undefined) {
          const o = typeof r.result === "number" ? r.result : (r.result && r.result.opening);
          if (typeof o === "number") s.opening = o;
        }
        break;
      case "feature": case "find_hand": case "measurement":
        s.views.push({ kind: "feature", rec: r });
        break;
      case "run_end":
        s.end = r;
        if (s.start) s.status.set(s.start.plan, r.status === "succeeded" ? (s.failures.length ? "recovered" : "ok") : "failed");
        break;
      case "step_skipped": s.skipped.add(r.step); break;
      default: break;
    }
  }
  // recovery plans: ok once the step they recovered ran on, failed if it failed
  for (const [path, st] of s.status) {
    if (st !== "running") continue;
    const n = resolve(path);
    if (n && n.kind === "recovery" && !s.stack.some((x) => x.path.startsWith(path + "/"))) {
      const parentSt = s.status.get(n.parent);
      s.status.set(path, parentSt === "failed" ? "failed" : "ok");
    }
  }
  return s;
}

function nodeStatus(n, s) {
  const own = s.status.get(n.id);
  if (own) return own;
  if (n.kind === "frame") {  // a plan frame: from its steps
    const kids = n.children.map((c) => nodeStatus(c, s));
    for (const want of ["running", "failed", "recovered", "ok"]) if (kids.includes(want)) return want;
  }
  return "notrun";
}

// ------------------------------------------------------------------ rendering
const STATUS_TEXT = { notrun: "not run", running: "running", ok: "ok", failed: "failed", recovered: "recovered" };
let cursor = 0;
const treeRows = new Map();

function buildTree() {
  const box = $("tree");
  box.innerHTML = "";
  treeRows.clear();
  if (!root) { box.textContent = "no plan yet"; return; }
  const ul = document.createElement("ul");
  ul.appendChild(treeItem(root));
  box.appendChild(ul);
}
function treeItem(n) {
  const li = document.createElement("li");
  li.dataset.path = n.id;
  const row = document.createElement("div");
  row.className = "row";
  row.title = (n.where || "") + (n.when ? "\nwhen " + n.when : "");
  row.innerHTML = '<span class="dot"></span><span class="name">' + esc(n.name) + '</span>' +
    '<span class="kind">' + esc(n.label || n.kind) + (n.when ? " (when …)" : "") + '</span>' +
    '<span class="status muted"></span>' +
    (n.src ? '<span class="src">' + esc(n.src) + '</span>' : "");
  row.addEventListener("click", () => jumpToStep(n.id));
  li.appendChild(row);
  for (const r of (n.routes || []).concat(n.plan_routes || [])) {
    const d = document.createElement("div");
    d.className = "route";
    d.textContent = "on " + r.match + " → " + r.action + (r.src ? "  (" + r.src + ")" : "");
    li.appendChild(d);
  }
  if (n.children.length) {
    const ul = document.createElement("ul");
    for (const c of n.children) ul.appendChild(treeItem(c));
    li.appendChild(ul);
  }
  treeRows.set(n.id, li);
  return li;
}
function paintTree(s, current) {
  for (const [path, li] of treeRows) {
    const n = nodes.get(path);
    const st = nodeStatus(n, s);
    li.className = "st-" + st;
    li.dataset.status = STATUS_TEXT[st];
    const row = li.firstChild;
    row.querySelector(".status").textContent = STATUS_TEXT[st] + (st === "notrun" && s.skipped.has(path) ? " (skipped: when false)" : "");
    row.classList.toggle("current", current !== null && resolve(current) === n);
  }
}
function jumpToStep(path) {
  for (let k = cursor + 1; k < REC.length; k++) if (REC[k].kind === "step_start" && REC[k].step === path) return go(k);
  for (let k = 0; k < REC.length; k++) if (REC[k].kind === "step_start" && REC[k].step === path) return go(k);
}

function describe(r) {
  switch (r.kind) {
    case "step_start": return (r.skill || (r.plan ? "plan " + r.plan : "loop")) + " " + fmt(r.args || "");
    case "step_end": return "outcome " + r.outcome;
    case "hardware": return r.part + "." + r.command + (r.error ? " → " + r.error : "");
    case "failure": return r.failure.code + ": " + r.failure.message;
    case "decision": return r.action + " (" + (r.route ? shortSrc(r.route.source) : "no route") + "): " + r.reason;
    case "fault": return r.event + " " + r.fault + " on " + r.command;
    case "world": return r.ops.map((o) => o.op).join(", ") + " (" + r.phase + ")";
    case "saved": return r.name + " = " + fmt(r.value);
    case "loop": return "iteration " + r.iteration + (r.done ? " — done" : " — again");
    case "guard": return (r.ok ? "rules " + (r.rules || []).join(",") + " hold" : "rule " + r.rule + " violated");
    case "truth": return "true poses";
    case "frame": return "camera frame #" + r.id;
    case "window": return "window read #" + r.read + " pixels";
    case "run_end": return r.status + " after " + r.steps + " skill calls";
    case "recover": return "recovery plan " + r.plan;
    default: return r.what || r.step || "";
  }
}

function paintNow(s) {
  const r = REC[cursor];
  $("now").innerHTML = r ? '<b>' + esc(r.kind) + '</b> <span class="mono">' + esc(r.step || "") + '</span><br>' +
    esc(describe(r)) : "no records yet";
  const st = $("stack");
  st.innerHTML = s.stack.length || s.failing ? "" : '<li class="muted">nothing running</li>';
  const frames = s.failing ? s.stack.concat([s.failing]) : s.stack;
  for (const f of frames) {
    const li = document.createElement("li");
    const what = f.rec.skill || (f.rec.plan ? "plan " + f.rec.plan : "loop");
    li.textContent = f.path + "  [" + what + "]  " + shortSrc(f.rec.src) + (f === s.failing ? "  — failed, being handled" : "");
    if (f === s.failing) li.className = "failing";
    st.appendChild(li);
  }
  const sk = s.lastSkill;
  const box = $("skill");
  if (!sk) { box.innerHTML = '<span class="muted">no skill called yet</span>'; return; }
  const end = sk.end;
  box.innerHTML = '<div><b>' + esc(sk.start.skill) + '</b> <span class="mono">' + esc(sk.path) + '</span> ' +
    'attempt ' + sk.start.attempt + ' <span class="muted">' + esc(shortSrc(sk.start.src)) + '</span></div>' +
    '<div>args: <code>' + esc(fmt(sk.start.args, 4)) + '</code></div>' +
    '<div>result: ' + (end ? (end.outcome === "ok" ? '<code>' + esc(fmt(end.result === undefined ? null : end.result, 4)) + '</code>'
      : '<span class="badge b-failed">' + esc(end.outcome) + '</span>') : '<span class="badge b-running">running</span>') + '</div>';
}

function paintFailures(s) {
  const box = $("failures");
  if (!s.failures.length) { box.innerHTML = '<span class="muted">no failure so far</span>'; return; }
  box.innerHTML = "";
  s.failures.forEach((f, idx) => {
    const d = document.createElement("div");
    d.className = "failure" + (idx === s.failures.length - 1 ? " current" : "");
    const dec = f.decision;
    const route = dec && dec.route;
    d.innerHTML = '<div><b>' + esc(f.rec.failure.code) + '</b> at <span class="mono">' + esc(f.rec.step) +
      '</span> (phase ' + esc(f.rec.phase) + ', attempt ' + f.rec.attempt + ', t ' + f.rec.t.toFixed(2) + ' s)</div>' +
      '<div>' + esc(f.rec.failure.message) + '</div>' +
      (dec ? '<div>decided: <b class="action">' + esc(dec.action) + '</b> — ' + esc(dec.reason) + '</div>' +
        '<div>route: <code class="route-src" title="' + esc(route ? route.source : "") + '">' +
      esc(route ? shortSrc(route.source) : "no route matched") + '</code>' +
        (route && route.match ? ' match <code>' + esc(fmt(route.match)) + '</code>' : '') + '</div>'
        : '<div class="muted">not decided yet</div>');
    d.addEventListener("click", () => go(f.at));
    box.appendChild(d);
  });
}

function paintFaults(s) {
  const box = $("faults");
  if (!s.faults.length) { box.innerHTML = '<span class="muted">no fault injected so far</span>'; return; }
  box.innerHTML = "";
  for (const f of s.faults) {
    const d = document.createElement("div");
    d.className = "fault";
    const span = f.end !== null && f.end !== undefined ? f.start.toFixed(2) + "–" + f.end.toFixed(2) + " s" : "from " + f.start.toFixed(2) + " s";
    d.innerHTML = '<b>' + esc(f.fault) + '</b> ' + esc(f.event === "end" ? "ended" : "took effect") + ' on <code>' +
      esc(f.command) + '</code> call ' + esc(f.call) + ', ' + span + ', ' + esc(f.persistence) +
      (f.disables && f.disables.length ? ', disables ' + esc(f.disables.join(", ")) : '') +
      ' <span class="muted">' + esc(fmt(f.details)) + '</span>';
    box.appendChild(d);
  }
}

const WM_ROWS = [
  ["WM5 size", (o) => inch(o.size) + " in", "size"],
  ["WM6 c.t.c.", (o) => pose(o.ctc), "ctc"],
  ["WM7 c.t.c. status", (o) => o.ctc_status, "ctc_status"],
  ["WM8 h.t.c.", (o) => pose(o.htc) + (o.htc_known ? " (from a grasp)" : " (copied)"), "htc", "htc_known"],
  ["WM9 supports", (o) => o.supports || "—", "supports"],
  ["WM10 support", (o) => o.support || "unsupported", "support"],
  ["WM11 stable", (o) => fmt(o.stable), "stable"],
  ["WM12 firmly held", (o) => fmt(o.firmly_held), "firmly_held"],
  ["WM4 in the hand", (o) => o.in_hand ? "along x " + inch(o.in_hand.along_x) + ", y " + inch(o.in_hand.along_y) + " in" : "—", "in_hand"],
  ["WM13 visibility", (o) => fmt(o.visibility, 3), "visibility"],
  ["WM14 normals", (o) => o.normals && o.normals.length ? o.normals.map((n) => "(" + n.map((v) => v.toFixed(2)).join(", ") + ")").join(" ") : "—", "normals"],
];

function currentStep(s) {
  for (let j = s.stack.length - 1; j >= 0; j--) if (s.stack[j].rec.skill) return s.stack[j];
  return null;
}

function paintWorld(s) {
  const box = $("world");
  if (!s.world) { box.innerHTML = '<span class="muted">the trace has no world_start record (written by planexec run)</span>'; return; }
  const r = REC[cursor];
  const frameOf = currentStep(s);
  const stepPath = frameOf ? frameOf.path : (r && r.step);
  const since = frameOf ? frameOf.at : -1;
  const diffs = [];
  for (const w of s.worldRecs) {
    if (w.rec.step === stepPath && w.at >= since) for (const op of w.rec.ops) for (const d of op.diff) diffs.push({ op: op.op, phase: w.rec.phase, d: d });
  }
  const changed = new Set(diffs.map((x) => x.d.field));
  const w = s.world;
  const names = Object.keys(w.objects || {}).sort();
  let html = '<div>WM1 held: <b' + (changed.has("held") ? ' class="changed"' : '') + '>' + esc(w.held || "nothing") + '</b></div>';
  html += '<table><tr><th></th>' + names.map((n) => '<th>' + esc(n) + '</th>').join("") + '</tr>';
  for (const [label, show, ...fields] of WM_ROWS) {
    html += '<tr><th>' + label + '</th>';
    for (const n of names) {
      const hit = fields.some((f) => changed.has("objects." + n + "." + f)) || changed.has("objects." + n);
      html += '<td' + (hit ? ' class="changed"' : '') + '>' + esc(show(w.objects[n])) + '</td>';
    }
    html += '</tr>';
  }
  html += '</table>';
  const known = Object.entries(w.squares || {}).filter(([, q]) => q.known);
  html += '<div style="margin-top:4px">WM2/WM3 image corrections known for ' + (known.length ? known.map(([k, q]) =>
    '<span' + (changed.has("squares." + k + ".dx") || changed.has("squares." + k + ".known") ? ' class="changed"' : '') + '>square (' + esc(k) + '): dx ' +
    q.dx.toFixed(1) + ', dy ' + q.dy.toFixed(1) + '</span>').join("; ") : '<span class="muted">no square</span>') + '</div>';
  html += '<h2 style="margin-top:8px">The diff ' + esc(stepPath || "this step") + ' made</h2>';
  html += diffs.length ? '<table class="diff">' + diffs.map((x) => '<tr><td class="mono">' + esc(x.d.field) + '</td><td>' + esc(x.op) + ' (' + esc(x.phase) +
    ')</td><td class="mono">' + esc(fmt(x.d.old, 4)) + ' → ' + esc(fmt(x.d.new, 4)) + '</td></tr>').join("") + '</table>' : '<span class="muted">no change (yet)</span>';
  box.innerHTML = html;
}

// the camera frame with the windows read on it and the features found (image coordinates)
const COLORS = { window: "#ffb300", predicted: "#00e5ff", found: "#ff1744", side: "#00e676", missed: "#ff00ff" };
function pts(v) {
  if (!Array.isArray(v) || !v.length) return [];
  if (v.length === 2 && typeof v[0] === "number" && typeof v[1] === "number") return isFinite(v[0]) && isFinite(v[1]) ? [[v[0], v[1]]] : [];
  return v.flatMap(pts);
}
function winRect(w) {
  const lx = Math.floor(w.x + 0.5) - Math.floor(w.width / 2);
  const ty = Math.floor(w.y + 0.5) - Math.floor(w.height / 2);
  return { x: lx - 0.5, y: ty - 0.5, w: w.width, h: w.height };
}
function paintCamera(s) {
  const box = $("camera-view");
  box.innerHTML = "";
  if (!s.frame) {
    box.innerHTML = '<span class="muted">' + (DATA.live || REC.some((r) => r.kind === "frame") ? "no window read yet" :
      "no camera frames in this trace (run with --html, --serve, --record or --frames)") + '</span>';
    $("camera-caption").textContent = "";
    return;
  }
  const f = s.frame;
  const svg = el("svg", { viewBox: "-0.5 -0.5 " + f.width + " " + f.height });
  const img = el("image", { x: -0.5, y: -0.5, width: f.width, height: f.height, preserveAspectRatio: "none", style: "image-rendering: pixelated" });
  img.setAttributeNS("http://www.w3.org/1999/xlink", "href", "data:image/png;base64," + f.png);
  img.setAttribute("href", "data:image/png;base64," + f.png);
  svg.appendChild(img);
  let last = null;
  for (const v of s.views) {
    if (v.kind === "window") {
      const a = (v.rec.args || [])[0];
      if (!a || a.x === undefined) continue;
      const q = winRect(a);
      svg.appendChild(el("rect", { x: q.x, y: q.y, width: q.w, height: q.h, fill: "none", stroke: v.rec.error ? COLORS.missed : COLORS.window, "stroke-width": 0.6 }));
      svg.appendChild(el("text", { x: q.x + 0.5, y: q.y - 1, fill: COLORS.window, "font-size": 5 }, "#" + v.n));
      last = v;
      continue;
    }
    const r = v.rec;
    for (const [x, y] of pts(r.predicted)) svg.appendChild(el("path", { d: `M${x - 3} ${y}h6M${x} ${y - 3}v6`, stroke: COLORS.predicted, "stroke-width": 0.6 }));
    const found = r.found;
    if (found && typeof found === "object" && !Array.isArray(found) && found.vertex) {
      const [vx, vy] = found.vertex;
      for (const sd of found.sides || []) svg.appendChild(el("line", { x1: vx, y1: vy, x2: vx + 12 * sd[0], y2: vy + 12 * sd[1], stroke: COLORS.side, "stroke-width": 0.6 }));
      svg.appendChild(el("circle", { cx: vx, cy: vy, r: 2.5, fill: "none", stroke: COLORS.found, "stroke-width": 0.6 }));
    } else if (r.kind === "find_hand") {
      for (const [x, y] of pts(r.right).concat(pts(r.left))) svg.appendChild(el("circle", { cx: x, cy: y, r: 2.5, fill: "none", stroke: COLORS.found, "stroke-width": 0.6 }));
    } else if (found) {
      for (const [x, y] of pts(found)) svg.appendChild(el("circle", { cx: x, cy: y, r: 2.5, fill: "none", stroke: COLORS.found, "stroke-width": 0.6 }));
    } else {
      for (const [x, y] of pts(r.predicted)) svg.appendChild(el("circle", { cx: x, cy: y, r: 5, fill: "none", stroke: COLORS.missed, "stroke-width": 0.6 }));
    }
  }
  box.appendChild(svg);
  const reads = s.views.filter((v) => v.kind === "window").length;
  $("camera-caption").textContent = "frame #" + f.id + ", " + reads + " window read(s) on it" +
    (last ? "; last: read #" + last.n + " at (" + last.rec.args[0].x.toFixed(1) + ", " + last.rec.args[0].y.toFixed(1) + ")" : "") +
    " — planexec view TRACE --window N -o win.png draws read N as the corner-finder saw it";
}

// the table seen from above: believed (world model, arm) against true (simulator)
let tableBox = null;
function tableBounds() {
  if (tableBox) return tableBox;
  const xs = [], ys = [];
  const add = (x, y) => { if (isFinite(x) && isFinite(y)) { xs.push(x); ys.push(y); } };
  for (const r of REC) {
    if (r.kind === "truth") { for (const c of Object.values(r.cubes)) add(c[0], c[1]); if (r.target) add(r.target[0], r.target[1]); }
    if (r.kind === "world_start") for (const o of Object.values(r.state.objects || {})) if (o.ctc) add(o.ctc.x, o.ctc.y);
  }
  if (!xs.length) { xs.push(-0.1, 0.1); ys.push(-0.1, 0.1); }
  const pad = 3 * INCH;
  let x0 = Math.min(...xs) - pad, x1 = Math.max(...xs) + pad, y0 = Math.min(...ys) - pad, y1 = Math.max(...ys) + pad;
  const side = Math.max(x1 - x0, y1 - y0, 8 * INCH);
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  tableBox = { x0: cx - side / 2, y0: cy - side / 2, side: side };
  return tableBox;
}
function square(svg, T, x, y, size, yaw, attrs) {
  const h = size / 2, c = Math.cos(yaw), s = Math.sin(yaw);
  const p = [[-h, -h], [h, -h], [h, h], [-h, h]].map(([a, b]) => T(x + a * c - b * s, y + a * s + b * c));
  svg.appendChild(el("polygon", Object.assign({ points: p.map((q) => q.join(",")).join(" ") }, attrs)));
}
function paintTable(s) {
  const box = $("table-view");
  box.innerHTML = "";
  const B = tableBounds();
  const W = 500, k = W / B.side;
  const T = (x, y) => [((x - B.x0) * k).toFixed(1), ((B.y0 + B.side - y) * k).toFixed(1)];
  const svg = el("svg", { viewBox: "0 0 " + W + " " + W });
  const sq = 4 * INCH;
  for (let g = Math.ceil((B.x0 + 20 * INCH) / sq) * sq - 20 * INCH; g <= B.x0 + B.side; g += sq) {
    const [gx] = T(g, 0);
    svg.appendChild(el("line", { x1: gx, y1: 0, x2: gx, y2: W, stroke: "#e0e0e0" }));
  }
  for (let g = Math.ceil((B.y0 + 20 * INCH) / sq) * sq - 20 * INCH; g <= B.y0 + B.side; g += sq) {
    const [, gy] = T(0, g);
    svg.appendChild(el("line", { x1: 0, y1: gy, x2: W, y2: gy, stroke: "#e0e0e0" }));
  }
  if (s.world) {  // squares whose image corrections are known (WM3)
    for (const [key, q] of Object.entries(s.world.squares || {})) {
      if (!q.known) continue;
      const [i, j] = key.split(",").map(Number);
      const [ax, ay] = T(-20 * INCH + i * sq, -20 * INCH + (j + 1) * sq);
      svg.appendChild(el("rect", { x: ax, y: ay, width: sq * k, height: sq * k, fill: "#e8f5e9" }));
    }
  }
  const t = s.truth;
  if (t && t.target) {
    const goalCube = DATA.goal_object && s.sizes ? s.sizes[DATA.goal_object] : null;
    const size = goalCube || (s.sizes ? Math.min(...Object.values(s.sizes)) : INCH);
    const bottom = t.cubes[DATA.goal_on] || null;
    square(svg, T, t.target[0], t.target[1], size, bottom ? bottom[3] : 0, { fill: "none", stroke: "#2e7d32", "stroke-width": 2, "stroke-dasharray": "2 3" });
    const [gx, gy] = T(t.target[0], t.target[1]);
    svg.appendChild(el("text", { x: +gx + 4, y: +gy - 4, fill: "#2e7d32", "font-size": 11 }, "goal (truth)"));
  }
  if (t) {
    for (const [name, c] of Object.entries(t.cubes)) {
      const size = s.sizes ? s.sizes[name] : INCH;
      square(svg, T, c[0], c[1], size, c[3], { fill: "rgba(142,36,170,0.10)", stroke: "#8e24aa", "stroke-width": 1.5, "stroke-dasharray": "5 3" });
      const [lx, ly] = T(c[0] + size / 2, c[1] - size / 2);
      svg.appendChild(el("text", { x: +lx + 3, y: +ly + 11, fill: "#8e24aa", "font-size": 11 }, name + " true" + (t.held === name ? " (held)" : "")));
    }
    const [hx, hy] = T(t.hand[0], t.hand[1]);
    svg.appendChild(el("circle", { cx: hx, cy: hy, r: 6, fill: "none", stroke: "#8e24aa", "stroke-width": 1.5, "stroke-dasharray": "3 2" }));
  }
  if (s.world) {
    for (const [name, o] of Object.entries(s.world.objects || {})) {
      const p = o.ctc && o.ctc_status !== "unknown" ? o.ctc : (o.htc || o.ctc);
      if (!p) continue;
      square(svg, T, p.x, p.y, o.size, p.yaw || 0, { fill: "rgba(21,101,192,0.10)", stroke: "#1565c0", "stroke-width": 1.5 });
      const [lx, ly] = T(p.x - o.size / 2, p.y + o.size / 2);
      svg.appendChild(el("text", { x: lx, y: +ly - 4, fill: "#1565c0", "font-size": 12, "font-weight": 600 }, name + " believed"));
    }
  }
  const hb = s.handBelieved;
  if (hb) {
    const [hx, hy] = T(hb.x, hb.y);
    svg.appendChild(el("path", { d: `M${+hx - 7} ${hy}h14M${hx} ${+hy - 7}v14`, stroke: "#1565c0", "stroke-width": 2 }));
    if (s.opening !== null) {  // the fingers along the closing axis (h.c.s. x)
      const c = Math.cos(hb.yaw || 0), sn = Math.sin(hb.yaw || 0), h = s.opening / 2;
      for (const sign of [-1, 1]) {
        const [fx, fy] = T(hb.x + sign * h * c, hb.y + sign * h * sn);
        svg.appendChild(el("circle", { cx: fx, cy: fy, r: 3, fill: "#1565c0" }));
      }
    }
  }
  svg.appendChild(el("text", { x: W / 2, y: W - 6, "text-anchor": "middle", fill: "#888", "font-size": 11 }, "camera side (−y)   grid: 4 in table squares"));
  box.appendChild(svg);
}

// ------------------------------------------------------------------ events list, timeline
function paintEvents() {
  const box = $("events-body");
  box.innerHTML = "";
  const from = Math.max(0, cursor - 12), to = Math.min(REC.length, cursor + 13);
  for (let k = from; k < to; k++) {
    const r = REC[k];
    const tr = document.createElement("tr");
    tr.className = "k-" + r.kind + (k === cursor ? " current" : "");
    tr.innerHTML = '<td class="mono">' + r.seq + '</td><td class="mono">' + r.t.toFixed(3) + '</td><td>' + esc(r.kind) +
      '</td><td class="mono">' + esc((r.step || "").split("/").slice(-2).join("/")) + '</td><td>' + esc(describe(r)).slice(0, 160) + '</td>';
    tr.addEventListener("click", () => go(k));
    box.appendChild(tr);
  }
}
function endTime() { return REC.length ? REC[REC.length - 1].t : 0; }
function paintTimeline() {
  const svg = $("timeline");
  svg.innerHTML = "";
  const W = svg.clientWidth || 1000, T = Math.max(endTime(), 1e-6);
  svg.setAttribute("viewBox", "0 0 " + W + " 26");
  for (let k = 0; k < REC.length; k++) {
    const r = REC[k];
    let colour = null, h = 8;
    if (r.kind === "failure") { colour = "#c62828"; h = 22; }
    else if (r.kind === "fault") { colour = "#ef8f00"; h = 16; }
    else if (r.kind === "step_start" && r.skill) { colour = "#90a4ae"; h = 8; }
    if (!colour) continue;
    const x = (r.t / T) * (W - 4) + 2;
    const mark = el("rect", { x: x - 1, y: 26 - h, width: r.kind === "failure" ? 3 : 1.5, height: h, fill: colour });
    if (r.kind === "failure") { mark.setAttribute("class", "failure-mark"); mark.dataset.index = k; }
    svg.appendChild(mark);
  }
  const x = ((REC[cursor] ? REC[cursor].t : 0) / T) * (W - 4) + 2;
  svg.appendChild(el("rect", { x: x - 1, y: 0, width: 2, height: 26, fill: "#1565c0" }));
}
$("timeline").addEventListener("click", (ev) => {
  const mark = ev.target.closest ? ev.target.closest(".failure-mark") : null;
  if (mark) return go(decided(+mark.dataset.index));
  const box = $("timeline").getBoundingClientRect();
  seekTime(((ev.clientX - box.left) / box.width) * endTime());
});

// ------------------------------------------------------------------ moving around
function indexAt(t) {  // the last record at or before simulated time t
  let lo = 0, hi = REC.length - 1, best = 0;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (REC[mid].t <= t + 1e-9) { best = mid; lo = mid + 1; } else hi = mid - 1;
  }
  return best;
}
function seekTime(t) { go(indexAt(t), true); }

let following = DATA.live;
function go(i, fromScrub) {
  if (!REC.length) return render();
  cursor = Math.max(0, Math.min(REC.length - 1, i));
  following = DATA.live && cursor === REC.length - 1;
  if (!fromScrub) $("scrub").value = REC[cursor].t;
  render();
}
function render() {
  const s = stateAt(cursor);
  const r = REC[cursor];
  $("clock").textContent = REC.length ? "t = " + r.t.toFixed(3) + " s of " + endTime().toFixed(3) + " s · record " + (cursor + 1) + "/" + REC.length : "waiting for the run…";
  $("scrub").max = endTime();
  const cur = currentStep(s);
  paintTree(s, cur ? cur.path : (r && r.step) || null);
  paintNow(s);
  paintFailures(s);
  paintFaults(s);
  paintWorld(s);
  paintCamera(s);
  paintTable(s);
  paintEvents();
  paintTimeline();
  let end = null;
  for (let k = REC.length - 1; k >= 0 && k >= REC.length - 5; k--) if (REC[k].kind === "run_end") end = REC[k];
  $("outcome").textContent = end ? "run " + end.status + " after " + end.steps + " skill calls" : (DATA.live ? "running…" : "the trace ends before the run did");
}

let playing = false, lastFrame = 0, playT = 0;
function play(on) {
  playing = on;
  $("play").textContent = on ? "❚❚ pause" : "► play";
  if (on) {
    if (cursor >= REC.length - 1) go(0);
    playT = REC[cursor].t;
    lastFrame = performance.now();
    requestAnimationFrame(tick);
  }
}
function tick(now) {
  if (!playing) return;
  const speed = +$("speed").value;
  playT += ((now - lastFrame) / 1000) * speed;
  lastFrame = now;
  const i = indexAt(playT);
  if (i !== cursor) go(i);
  if (cursor >= REC.length - 1 && !DATA.live) return play(false);
  requestAnimationFrame(tick);
}
function nextOf(pred, dir) {
  for (let k = cursor + dir; k >= 0 && k < REC.length; k += dir) if (pred(REC[k])) return go(k);
}
$("play").addEventListener("click", () => play(!playing));
$("prev").addEventListener("click", () => go(cursor - 1));
$("next").addEventListener("click", () => go(cursor + 1));
function decided(k) {  // a failure's moment of decision: the decision record after it
  for (let j = k + 1; j < REC.length && j < k + 50; j++) {
    if (REC[j].kind === "decision") return j;
    if (REC[j].kind === "failure") break;
  }
  return k;
}
function nextFailure() {
  for (let k = cursor + 1; k < REC.length; k++) {
    if (REC[k].kind === "failure" && decided(k) > cursor) return go(decided(k));
  }
}
$("next-failure").addEventListener("click", nextFailure);
$("scrub").addEventListener("input", (ev) => { play(false); seekTime(+ev.target.value); });
document.addEventListener("keydown", (ev) => {
  if (ev.target && ev.target.tagName === "SELECT") return;
  const step = (r) => r.kind === "step_start";
  if (ev.key === "ArrowRight") { ev.preventDefault(); ev.shiftKey ? nextOf(step, 1) : go(cursor + 1); }
  else if (ev.key === "ArrowLeft") { ev.preventDefault(); ev.shiftKey ? nextOf(step, -1) : go(cursor - 1); }
  else if (ev.key === "ArrowDown") { ev.preventDefault(); nextOf(step, 1); }
  else if (ev.key === "ArrowUp") { ev.preventDefault(); nextOf(step, -1); }
  else if (ev.key === "Home") go(0);
  else if (ev.key === "End") go(REC.length - 1);
  else if (ev.key === " ") { ev.preventDefault(); play(!playing); }
});

// ------------------------------------------------------------------ the live view
function live() {
  const state = $("live-state");
  state.textContent = "live";
  const src = new EventSource("events?from=" + REC.length);
  let pending = false;
  src.onmessage = (ev) => {
    const r = JSON.parse(ev.data);
    if (REC.length && r.seq <= REC[REC.length - 1].seq) return;  // a reconnect's repeat
    const grew = nodes.size;
    REC.push(r);
    noteForTree(r);
    if (nodes.size !== grew) buildTree();
    if (r.kind === "truth" || r.kind === "world_start") tableBox = null;
    if (r.kind === "run_start") $("title").textContent = r.plan + " (seed " + r.seed + ")";
    if (!pending) {  // repaint once per animation frame, however many records came
      pending = true;
      requestAnimationFrame(() => {
        pending = false;
        if (following) go(REC.length - 1);
        else render();
      });
    }
  };
  src.addEventListener("end", () => {  // the run is over and every record came
    src.close();
    DATA.live = false;
    state.textContent = "run over";
    go(following ? REC.length - 1 : cursor);
  });
  src.onerror = () => { if (DATA.live) state.textContent = "reconnecting…"; };
  window.planexecLive = src;
}

$("title").textContent = DATA.title;
$("goal").textContent = DATA.goal ? "goal: " + DATA.goal : "no goal stated";
buildTree();
$("scrub").max = endTime();
$("scrub").step = "any";
go(DATA.live ? REC.length - 1 : 0);
if (DATA.live) live();
window.planexecViewer = { records: REC, go: go, state: () => stateAt(cursor), cursor: () => cursor };
