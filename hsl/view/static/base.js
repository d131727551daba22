// The page's data, value formatting and one recorded run (steps, spans, call stacks).
const DATA = JSON.parse(document.getElementById("hsl-data").textContent);
// A value a file chose as text, whatever it is (an object's own "toString" is not called).
function txt(v) { return typeof v === "string" ? v : String(JSON.stringify(v) ?? v); }
const UNITS = byName(DATA.units); // SI unit -> [display name, factor], as hsl.units.DISPLAY
const ROW = 22; // px, one table row (matches --row in the CSS)

// ------------------------------------------------------------------ small helpers
// (el, svg, byName and value formatting: the common part, hsl/static/common.js)
function clamp(x, lo, hi) { return Math.max(lo, Math.min(hi, x)); }
function show(v, unit) { return showIn(UNITS, DATA.zero, v, unit); }
// How a run ended: "error" when it stopped on an error, else success or failure.
function outcomeText(o) { return o.error ? "error" : o.success ? "success" : "failure"; }
// Who chose the run's steps: its teacher, its policy (hsl run --policy records it), or both.
function chooser(run) {
  const src = run.source || {};
  const who = [];
  if (src.policy) who.push(`policy ${txt(src.policy)}` + (src.learned === "all" ? " (every skill learned)" : ""));
  if (run.teacher) who.push(`teacher ${txt(run.teacher)}`);
  return who.length ? who.join(", ") : "no teacher or policy recorded";
}
function hue(name) {
  let h = 2166136261;
  for (let i = 0; i < name.length; i++) h = Math.imul(h ^ name.charCodeAt(i), 16777619);
  return ((h >>> 0) % 360);
}
function bsearch(arr, x) { // first index with arr[i] > x
  let lo = 0, hi = arr.length;
  while (lo < hi) { const m = (lo + hi) >> 1; if (arr[m] <= x) lo = m + 1; else hi = m; }
  return lo;
}

// ------------------------------------------------------------------ one recorded run
class Run {
  constructor(d, index) {
    Object.assign(this, d);
    this.signatures = byName();
    for (const [k, s] of Object.entries(d.signatures || {})) {
      this.signatures[k] = Object.assign({}, s, { calls: byName(s.calls) });
    }
    this.index = index;
    this.S = d.steps;
    this.kindOf = this.names.map((nm) => (this.signatures[nm] ? "skill" : "action"));
    this.buildSpans();
  }
  skill(i) { return this.names[this.S.skill[i]]; }
  op(i) { const k = this.S.op[i]; return k < 0 ? null : this.names[k]; }
  prev(i) { const k = this.S.prev[i]; return k < 0 ? null : this.names[k]; }
  callee(skill, name) { const s = this.signatures[skill]; return s ? s.calls[name] : null; }
  opKind(i) {
    const op = this.op(i);
    if (op === null) return "return";
    const c = this.callee(this.skill(i), op);
    return c ? c.kind : this.kindOf[this.S.op[i]];
  }
  fields(i, which) {
    const sig = this.signatures[this.skill(i)];
    if (!sig) return [];
    if (which === "args") return sig.params;
    if (which === "ret") { const c = this.callee(this.skill(i), this.prev(i)); return c ? c.returns : []; }
    if (this.op(i) === null) return sig.returns;
    const c = this.callee(this.skill(i), this.op(i));
    return c ? c.params : [];
  }
  values(i, which) { return this.S[which === "op" ? "op_args" : which][i]; }
  call(name, vals, fields) {
    return name + "(" + vals.map((v, k) => show(v, fields[k] ? fields[k][1] : "")).join(", ") + ")";
  }
  activeText(i) { return this.call(this.skill(i), this.values(i, "args"), this.fields(i, "args")); }
  prevText(i) {
    const p = this.prev(i);
    return p === null ? "-" : this.call(p, this.values(i, "ret"), this.fields(i, "ret"));
  }
  opText(i) {
    const op = this.op(i);
    const vals = this.values(i, "op"), f = this.fields(i, "op");
    return op === null ? "return (" + vals.map((v, k) => show(v, f[k] ? f[k][1] : "")).join(", ") + ")"
      : this.call(op, vals, f);
  }
  // Skill activations (nested by depth) and actions (leaves), each [start, end) in steps.
  buildSpans() {
    const S = this.S, n = this.n;
    const start = [], end = [], depth = [], name = [], kind = [];
    const open = [];
    let maxDepth = 0;
    for (let i = 0; i < n; i++) {
      const d = S.depth[i], sk = S.skill[i];
      let cur = open[d];
      if (cur === undefined || S.cnt[i] === 0 || name[cur] !== sk) {
        open.length = d;
        cur = start.length;
        start.push(i); end.push(i + 1); depth.push(d); name.push(sk); kind.push(0);
        open[d] = cur;
      } else open.length = d + 1;
      for (let k = 0; k <= d; k++) if (open[k] !== undefined) end[open[k]] = i + 1;
      const op = S.op[i];
      if (op >= 0 && this.opKind(i) === "action") {
        start.push(i); end.push(i + 1); depth.push(d + 1); name.push(op); kind.push(1);
        maxDepth = Math.max(maxDepth, d + 1);
      }
      maxDepth = Math.max(maxDepth, d);
    }
    this.spans = { start, end, depth, name, kind };
    this.maxDepth = maxDepth;
    const rows = [];
    for (let d = 0; d <= maxDepth; d++) rows.push([]);
    for (let s = 0; s < start.length; s++) rows[depth[s]].push(s);
    this.rows = rows.map((r) => Int32Array.from(r));
    this.rowEnds = this.rows.map((r) => Float64Array.from(r, (s) => end[s]));
  }
  // The activations enclosing step i, outermost first: [skill text, step index].
  stackAt(i) {
    const out = [];
    let need = this.S.depth[i] - 1;
    for (let j = i - 1; j >= 0 && need >= 0; j--) {
      if (this.S.depth[j] === need) { out.unshift(j); need--; }
    }
    out.push(i);
    return out;
  }
  frameAt(i) {
    const f = this.frames;
    if (!f || !f.steps.length) return null;
    const k = bsearch(f.steps, i) - 1;
    return k < 0 ? null : { index: k, step: f.steps[k], src: f.images[k] };
  }
  label() {
    const o = this.outcome || {};
    return `${txt(this.name)} (${txt(this.task)}, seed ${txt(this.seed ?? "-")}, ${outcomeText(o)})`;
  }
}

