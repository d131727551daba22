const PAGE = JSON.parse(document.getElementById("units").textContent);
const UNITS = byName(PAGE.units), ZERO = PAGE.zero;  // hsl.units.DISPLAY and ZERO
const TOKEN = new URLSearchParams(location.search).get("token") || "";
let client = sessionStorage.getItem("hsl-teach-client");
if (!client) {
  const b = new Uint8Array(12);
  crypto.getRandomValues(b);
  client = Array.from(b, (x) => x.toString(16).padStart(2, "0")).join("");
  sessionStorage.setItem("hsl-teach-client", client);
}
const url = (path, extra) => path + "?" + new URLSearchParams({ token: TOKEN, client, ...(extra || {}) });
const $ = (id) => document.getElementById(id);
const T = { state: null, role: "", camera: null, version: 0, frame: -1, clicked: null,
            latencies: [], sent: 0, gone: false };
window.hslTeach = T;

// (el, svg, byName and value formatting: the common part, hsl/static/common.js)
const num = fmtNum;  // a field's value, as it is edited
function unitOf(u) { return UNITS[u || ""] || [u || "", 1]; }
const show = (v, unit) => showIn(UNITS, ZERO, v, unit);
const call = (name, vals) => name + "(" + vals.map((a) => show(a.value, a.unit)).join(", ") + ")";

// ------------------------------------------------------------ talking to the server
async function send(msg) {
  if (T.role !== "drive" || !T.state || !T.state.ask_v) return;
  T.clicked = performance.now();
  T.sent++;
  const r = await fetch(url("/send"), { method: "POST", headers: { "Content-Type": "application/json" },
    body: JSON.stringify({ v: T.state.ask_v, ...msg }) });
  if (r.status === 403) say("Another tab drives the robot; this one watches.");
}
async function poll() {
  while (!T.gone) {
    let d;
    const cam = T.camera; // the frame that comes with the state is this camera's
    try {
      T.abort = new AbortController();
      const r = await fetch(url("/state", { after: T.version, camera: T.camera || "" }),
        { cache: "no-store", signal: T.abort.signal });
      if (r.status === 403) { end("This address is not the one this run printed (403)."); return; }
      d = await r.json();
    } catch (e) {
      if (e.name === "AbortError") continue; // turned to another camera: ask again for it
      end(T.state && T.state.phase === "over" ? "The run is over; this page can be closed."
        : "The run has stopped (its server is gone).");
      return;
    }
    const roleChanged = d.role !== T.role;
    T.role = d.role;
    if (d.state.v !== T.version || roleChanged) {
      T.version = d.state.v; T.state = d.state; T.image = cam === T.camera ? d.image : null; $("question").dataset.id = ""; draw();
    }
    drawRole();
    if (d.state.closed) { end("The run is over; this page can be closed."); return; }
  }
}
function end(text) { T.gone = true; say(text); document.body.dataset.gone = "1"; }
function say(text) { $("status").textContent = text; }

// ------------------------------------------------------------ drawing the state
function drawRole() {
  const r = $("role");
  r.textContent = T.role === "drive" ? "you drive" : "watching (another tab drives)";
  r.dataset.role = T.role;
  document.body.dataset.role = T.role;
}
function draw() {
  const s = T.state;
  $("episode").textContent = s.task ? `${s.task}, seed ${s.seed}, episode ${s.episode + 1} of ${s.episodes}` : "";
  drawCameras(s);
  drawFrame(s);
  const stack = $("stack");
  stack.replaceChildren(...(s.stack || []).map((c, k) =>
    el("li", { class: s.kinds[k] }, call(c.skill, c.args), s.kinds[k] === "teacher" ? " (you)" : "")));
  const last = $("last");
  last.replaceChildren();
  if (s.last) {
    const l = s.last;
    last.append(el("span", { text: "Last choice: " }),
      el("code", { text: l.op === null ? "return (" + l.args.map((a) => show(a.value, a.unit)).join(", ") + ")" : call(l.op, l.args) }),
      l.ret && l.op !== null ? el("span", { text: " returned (" + l.ret.map((a) => a.name + " " + show(a.value, a.unit)).join(", ") + ")" }) : "");
  }
  say(s.phase === "ask" ? `${s.ask.skill} waits for your choice` : s.phase === "busy" ? `running: ${s.acting || ""}`
    : s.phase === "start" ? "Waiting for the robot..." : s.phase === "over" ? "The run is over." : "");
  drawEnd(s);
  drawQuestion(s);
  document.body.dataset.phase = s.phase;
  document.body.dataset.v = String(s.v);
}
function drawCameras(s) {
  const cams = s.cameras || [];
  if (T.camera === null || !cams.includes(T.camera)) T.camera = cams[0] || null;
  $("cameras").replaceChildren(...cams.map((c) => el("button", { "data-camera": c, "aria-pressed": String(c === T.camera),
    text: c, onclick: () => { T.camera = c; draw(); if (T.abort) T.abort.abort(); } })));
}
function drawFrame(s) {
  const img = $("frame");
  if (T.camera !== null && (s.frame !== T.frame || img.dataset.camera !== T.camera)) {
    const n = s.frame;
    img.onload = () => {
      img.dataset.frame = String(n);
      if (T.clicked !== null) { T.latencies.push(performance.now() - T.clicked); T.clicked = null; }
    };
    img.dataset.camera = T.camera;
    img.src = T.image || url("/frame", { camera: T.camera, n });
    T.frame = n;
  }
  const layer = $("marks");
  layer.replaceChildren();
  layer.setAttribute("viewBox", "0 0 100 75");
  const marks = (s.phase === "ask" && s.ask.marks) || [];
  for (const m of marks) {
    if ((m.camera === null ? "default" : m.camera) !== T.camera) continue;
    const x = 100 * m.u, y = 75 * m.v, cls = "mark " + m.kind;
    layer.append(svg("circle", { cx: x, cy: y, r: 2.2, class: cls }),
                 svg("text", { x: x + 3, y: y - 2, class: cls, text: m.label }));
  }
}
function drawEnd(s) {
  const box = $("end");
  box.hidden = !(s.phase === "end" || s.phase === "over");
  box.replaceChildren();
  if (box.hidden) return;
  const r = s.result || {};
  box.dataset.success = String(!!r.success);
  box.append(el("h2", { class: r.success ? "ok" : "bad", text: r.success ? "Success" : "Failure" }));
  if (r.reason) box.append(el("p", { class: "reason", text: r.reason }));
  if (r.path) box.append(el("p", {}, "Demonstration saved: ", el("code", { class: "path", text: r.path })));
  if (r.pushed) box.append(el("p", { class: "pushed", text: r.pushed }));
  if (s.phase === "end" && T.role === "drive")
    box.append(el("button", { id: "next", text: "Next episode", onclick: () => send({ kind: "next" }) }));
  if (s.phase === "over") box.append(el("p", { text: s.summary || "" }));
}

// ------------------------------------------------------------ the question
function field(p) {
  const [uname, f] = unitOf(p.unit);
  let input;
  if (p.members) {
    input = el("select", {}, ...p.members.map((m) => el("option", { value: m, text: m, selected: m === p.value })));
  } else if (p.type === "bool") {
    input = el("select", {}, el("option", { value: "0", text: "false", selected: !p.value }),
      el("option", { value: "1", text: "true", selected: !!p.value }));
  } else {
    const shown = num(p.value * f);
    input = el("input", { type: "text", inputmode: "decimal", size: 7, value: shown, "data-shown": shown,
      "data-si": JSON.stringify(p.value) });
  }
  input.dataset.name = p.name;
  input.dataset.kind = p.members ? "enum" : p.type;
  input.dataset.factor = String(f);
  const range = p.min !== undefined && p.max !== undefined ? ` [${show(p.min, p.unit)}, ${show(p.max, p.unit)}]` : "";
  return el("label", { title: p.name + range }, el("span", { class: "pname", text: p.name }), input,
    el("span", { class: "unit", text: p.members || p.type === "bool" ? "" : uname }));
}
function setField(input, value) { // the exact value, as a suggestion or a jog gives it
  if (input.dataset.kind === "real") {
    const shown = num(value * parseFloat(input.dataset.factor));
    input.value = shown; input.dataset.shown = shown; input.dataset.si = JSON.stringify(value);
  } else input.value = String(input.dataset.kind === "bool" ? (value ? 1 : 0) : value);
}
function valuesOf(box) {
  return Array.from(box.querySelectorAll("input, select"), (i) => {
    if (i.dataset.kind === "enum") return i.value;
    if (i.dataset.kind === "bool") return parseInt(i.value, 10);
    if (i.value === i.dataset.shown) return JSON.parse(i.dataset.si); // untouched: exact
    const x = parseFloat(i.value);
    if (!Number.isFinite(x)) throw new Error(`${i.dataset.name}: "${i.value}" is not a number`);
    return x / parseFloat(i.dataset.factor);
  });
}
function choose(op, box, jogged) {
  try { send({ kind: "choose", op, args: valuesOf(box), jogged: !!jogged }); }
  catch (e) { $("error").textContent = e.message; }
}
function inputsTable(title, cls, vals) {
  return el("tr", { class: cls }, el("th", { text: title }),
    el("td", {}, vals.length ? vals.map((a) => el("span", { class: "val", "data-name": a.name },
      el("span", { class: "pname", text: a.name + " " }), show(a.value, a.unit))) : "-"));
}
function drawQuestion(s) {
  const q = $("question");
  if (s.phase !== "ask") { q.replaceChildren(); q.dataset.id = ""; return; }
  const a = s.ask;
  if (q.dataset.id === String(s.v)) return;
  q.dataset.id = String(s.v);
  const drive = T.role === "drive";
  const parts = [el("h2", {}, "Active skill ", el("code", { id: "skill", text: call(a.skill, a.args) }))];
  parts.push(el("table", { class: "inputs", id: "inputs" },
    inputsTable("arguments", "args", a.args),
    el("tr", { class: "cnt" }, el("th", { text: "step" }), el("td", { id: "cnt", text: String(a.cnt) })),
    el("tr", { class: "prev" }, el("th", { text: "previous callee" }),
      el("td", { id: "prev" }, a.prev === null ? "-" : el("code", { text: a.prev }))),
    inputsTable("its returns", "ret", a.ret)));
  if (a.readings.length)
    parts.push(el("table", { class: "readings" }, el("caption", { text: "The robot sees now" }),
      ...a.readings.map(([n, v, u]) => el("tr", {}, el("th", { text: n }), el("td", { text: show(v, u) })))));
  if (a.suggest) {
    const sg = a.suggest;
    const text = sg.op === null ? "return (" + sg.args.map((v, k) => show(v, a.returns[k] && a.returns[k].unit)).join(", ") + ")"
      : sg.op + "(" + sg.args.map((v, k) => { const c = a.calls.find((c) => c.name === sg.op); return show(v, c && c.params[k] ? c.params[k].unit : ""); }).join(", ") + ")";
    parts.push(el("div", { id: "suggest", "data-op": sg.op === null ? "" : sg.op },
      el("span", { text: `The ${s.suggesting} would choose ` }), el("code", { text }),
      drive ? el("button", { class: "use", text: "use it", onclick: () => useSuggestion(sg) }) : ""));
  }
  parts.push(el("p", { id: "error", class: "error", text: a.error || "" }));
  for (const c of a.calls) parts.push(callBox(c, drive));
  const rbox = el("div", { class: "call", id: "return", "data-callee": "" },
    el("button", { class: "choose", disabled: !drive, text: "return", onclick: () => choose(null, rbox.querySelector(".fields")) }),
    el("span", { class: "fields" }, a.returns.map(field)));
  parts.push(rbox);
  q.replaceChildren(...parts);
}
function callBox(c, drive) {
  const fields = el("span", { class: "fields" }, c.params.map(field));
  const box = el("div", { class: "call " + c.kind, "data-callee": c.name },
    el("button", { class: "choose", disabled: !drive, text: c.jogged ? `${c.name}: record the jogged motion` : c.name,
      onclick: () => choose(c.name, fields, c.jogged) }), fields);
  if (c.jogged) fields.querySelectorAll("input, select").forEach((i) => { i.disabled = true; });
  if (c.sensing) box.append(el("button", { class: "look", disabled: !drive, text: "look again",
    onclick: () => choose(c.name, fields, false) }));
  if (c.jog.length) {
    const pad = el("div", { class: "jog" });
    for (const [k, ax] of c.jog.entries()) {
      pad.append(el("span", { class: "axis" }, el("span", { text: ax.label + " " }),
        el("button", { class: "minus", "data-axis": k, disabled: !drive, text: "−" + show(ax.step, ax.unit), onclick: () => jog(c.name, k, -1) }),
        el("button", { class: "plus", "data-axis": k, disabled: !drive, text: "+" + show(ax.step, ax.unit), onclick: () => jog(c.name, k, 1) })));
    }
    pad.append(el("button", { class: "undo", disabled: !drive || !c.jogged, text: "undo last jog",
      onclick: () => send({ kind: "undo", callee: c.name }) }));
    box.append(pad);
  }
  return box;
}
function jog(callee, axis, steps) { send({ kind: "jog", callee, axis, steps }); }
function useSuggestion(sg) {
  const box = document.querySelector(`.call[data-callee="${sg.op === null ? "" : CSS.escape(sg.op)}"] .fields`);
  if (!box) return;
  Array.from(box.querySelectorAll("input, select")).forEach((i, k) => setField(i, sg.args[k]));
}
// Keys: jog the first jogging callee, Enter records it, Backspace undoes, l looks again.
document.addEventListener("keydown", (ev) => {
  const s = T.state;
  if (!s || s.phase !== "ask" || T.role !== "drive") return;
  if (ev.target && (ev.target.tagName === "INPUT" || ev.target.tagName === "SELECT")) return;
  const jc = s.ask.calls.find((c) => c.jog.length);
  if (jc) {
    const key = ev.key.length === 1 ? ev.key.toLowerCase() : ev.key;
    for (const [k, ax] of jc.jog.entries()) {
      const sign = ax.keys[0] === key ? 1 : ax.keys[1] === key ? -1 : 0;
      const alt = { ArrowUp: [0, 1], ArrowDown: [0, -1], ArrowLeft: [1, 1], ArrowRight: [1, -1] }[ev.key];
      const [ak, as] = alt || [-1, 0];
      if (sign || ak === k) { ev.preventDefault(); jog(jc.name, k, (sign || as) * (ev.shiftKey ? 5 : 1)); return; }
    }
    if (ev.key === "Enter" && jc.jogged) { ev.preventDefault(); send({ kind: "choose", op: jc.name, args: [], jogged: true }); return; }
    if (ev.key === "Backspace") { ev.preventDefault(); send({ kind: "undo", callee: jc.name }); return; }
  }
  const look = s.ask.calls.find((c) => c.sensing);
  if (look && ev.key === "l") { ev.preventDefault(); choose(look.name, document.querySelector(`.call[data-callee="${CSS.escape(look.name)}"] .fields`), false); }
});
poll();
document.body.dataset.ready = "1";
