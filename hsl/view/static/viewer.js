// hsl view: timeline, comparison and learning views of the data embedded in this page.
// Plain DOM, canvas and SVG; no network, no libraries.  Data is shown with textContent only,
// never parsed as HTML, so a skill name in a file cannot inject markup.
"use strict";
(function () {
  const DATA = JSON.parse(document.getElementById("hsl-data").textContent);
  const UNITS = DATA.units; // SI unit -> [display name, factor], as hsl.units.DISPLAY
  const ROW = 22; // px, one table row (matches --row in the CSS)

  // ------------------------------------------------------------------ small helpers
  function el(tag, attrs, ...kids) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v === null || v === undefined || v === false) continue;
      if (k === "class") e.className = v;
      else if (k === "text") e.textContent = v;
      else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
      else e.setAttribute(k, v === true ? "" : v);
    }
    for (const k of kids.flat(Infinity)) {
      if (k === null || k === undefined || k === false) continue;
      e.append(k instanceof Node ? k : document.createTextNode(String(k)));
    }
    return e;
  }
  const svgNS = "http://www.w3.org/2000/svg";
  function svg(tag, attrs, ...kids) {
    const e = document.createElementNS(svgNS, tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "text") e.textContent = v; else e.setAttribute(k, v);
    }
    for (const k of kids.flat(Infinity)) if (k) e.append(k);
    return e;
  }
  function clamp(x, lo, hi) { return Math.max(lo, Math.min(hi, x)); }

  // Python's "{:.Ng}" (hsl.units.show formats values with it).
  function fmtG(x, p) {
    let t = x.toPrecision(p);
    if (t.includes("e")) {
      let [m, e] = t.split("e");
      if (m.includes(".")) m = m.replace(/\.?0+$/, "");
      const n = parseInt(e, 10);
      return m + "e" + (n < 0 ? "-" : "+") + String(Math.abs(n)).padStart(2, "0");
    }
    return t.includes(".") ? t.replace(/\.?0+$/, "") : t;
  }
  // A value as a person reads it: 0.012 m -> "1.2cm", 1.5708 rad -> "90°" (hsl.units.show).
  function show(v, unit) {
    if (typeof v !== "number") return String(v);
    const [name, f] = UNITS[unit || ""] || [unit || "", 1];
    const x = v * f;
    let t;
    if (Number.isInteger(x) && Math.abs(x) < 1e9) t = String(x === 0 ? 0 : x);
    else t = fmtG(x, Math.abs(x) >= 1e-3 || x === 0 ? 4 : 3);
    return t + name;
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
      return `${this.name} (${this.task}, seed ${this.seed ?? "-"}, ${o.success ? "success" : "failure"})`;
    }
  }

  // ------------------------------------------------------------------ flame chart
  class Flame {
    constructor(parent, run, opts) {
      this.run = run;
      this.opts = Object.assign({ rowH: 20, axisH: 22, title: "" }, opts || {});
      this.wrap = el("div", { class: "flame" });
      this.canvas = el("canvas", { tabindex: "0", "aria-label": "flame chart of " + run.name });
      this.wrap.append(this.canvas);
      if (this.opts.title) this.wrap.append(el("div", { class: "label", text: this.opts.title }));
      parent.append(this.wrap);
      this.tip = document.getElementById("tip");
      this.x0 = 0; this.x1 = Math.max(1, run.n);
      this.selected = -1; this.marker = -1; this.match = null;
      this.peers = [];
      this.pending = false;
      this.bind();
      new ResizeObserver(() => this.resize()).observe(this.wrap);
      this.resize();
    }
    get height() { return this.opts.axisH + (this.run.maxDepth + 1) * this.opts.rowH + 4; }
    resize() {
      const dpr = window.devicePixelRatio || 1;
      const w = Math.max(200, this.wrap.clientWidth);
      this.canvas.style.height = this.height + "px";
      this.canvas.width = Math.round(w * dpr);
      this.canvas.height = Math.round(this.height * dpr);
      this.dpr = dpr; this.w = w;
      this.draw(true);
    }
    setView(x0, x1, fromPeer) {
      const n = Math.max(1, this.run.n), span = clamp(x1 - x0, Math.min(8, n), n);
      x0 = clamp(x0, 0, n - span);
      this.x0 = x0; this.x1 = x0 + span;
      this.draw();
      if (!fromPeer) for (const p of this.peers) p.setView(this.x0, this.x1, true);
    }
    fit() { this.setView(0, this.run.n); }
    zoom(f, at) {
      const x = at ?? (this.x0 + this.x1) / 2;
      this.setView(x - (x - this.x0) * f, x + (this.x1 - x) * f);
    }
    reveal(i) {
      const span = this.x1 - this.x0;
      if (i < this.x0 || i + 1 > this.x1) this.setView(i - span / 2, i + span / 2);
    }
    stepAt(px) { return Math.floor(this.x0 + px / this.w * (this.x1 - this.x0)); }
    bind() {
      const c = this.canvas;
      c.addEventListener("wheel", (e) => {
        e.preventDefault();
        const r = c.getBoundingClientRect();
        const at = this.x0 + (e.clientX - r.left) / this.w * (this.x1 - this.x0);
        if (Math.abs(e.deltaX) > Math.abs(e.deltaY) || e.shiftKey) {
          const d = (e.deltaX || e.deltaY) / this.w * (this.x1 - this.x0);
          this.setView(this.x0 + d, this.x1 + d);
        } else this.zoom(Math.exp(e.deltaY * 0.0015), at);
      }, { passive: false });
      let drag = null;
      c.addEventListener("pointerdown", (e) => {
        drag = { x: e.clientX, x0: this.x0, x1: this.x1, moved: false };
        c.setPointerCapture(e.pointerId);
      });
      c.addEventListener("pointermove", (e) => {
        if (drag) {
          const dx = e.clientX - drag.x;
          if (Math.abs(dx) > 3) { drag.moved = true; c.classList.add("dragging"); }
          if (drag.moved) {
            const d = -dx / this.w * (drag.x1 - drag.x0);
            this.setView(drag.x0 + d, drag.x1 + d);
          }
          return;
        }
        this.hover(e);
      });
      c.addEventListener("pointerup", (e) => {
        const r = c.getBoundingClientRect();
        if (drag && !drag.moved) {
          const i = this.stepAt(e.clientX - r.left);
          if (i >= 0 && i < this.run.n && this.opts.onSelect) this.opts.onSelect(i);
        }
        drag = null; c.classList.remove("dragging");
      });
      c.addEventListener("pointerleave", () => { this.tip.hidden = true; });
      c.addEventListener("keydown", (e) => {
        if (e.key === "+" || e.key === "=") this.zoom(0.7);
        else if (e.key === "-") this.zoom(1 / 0.7);
        else if (e.key === "0") this.fit();
        else return;
        e.preventDefault();
      });
    }
    spanAt(px, py) {
      const d = Math.floor((py - this.opts.axisH) / this.opts.rowH);
      if (d < 0 || d >= this.run.rows.length) return -1;
      const x = this.x0 + px / this.w * (this.x1 - this.x0);
      const row = this.run.rows[d], ends = this.run.rowEnds[d];
      const k = bsearch(ends, x);
      if (k < row.length && this.run.spans.start[row[k]] <= x) return row[k];
      return -1;
    }
    hover(e) {
      const r = this.canvas.getBoundingClientRect();
      const s = this.spanAt(e.clientX - r.left, e.clientY - r.top);
      if (s < 0) { this.tip.hidden = true; return; }
      const sp = this.run.spans, i = sp.start[s];
      const text = sp.kind[s] ? `action ${this.run.opText(i)}\nchosen at step ${i} by ${this.run.skill(i)}`
        : `${this.run.activeText(i)}\nsteps ${sp.start[s]}–${sp.end[s] - 1} (${sp.end[s] - sp.start[s]})`;
      this.tip.textContent = text;
      this.tip.hidden = false;
      this.tip.style.left = (e.clientX + 12) + "px";
      this.tip.style.top = (e.clientY + 14) + "px";
    }
    draw(now) {
      if (now) { this.paint(); return; }
      if (this.pending) return;
      this.pending = true;
      requestAnimationFrame(() => { this.pending = false; this.paint(); });
    }
    paint() {
      const g = this.canvas.getContext("2d"), run = this.run, sp = run.spans;
      const { rowH, axisH } = this.opts;
      const W = this.w, scale = W / (this.x1 - this.x0), x0 = this.x0, x1 = this.x1;
      g.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
      g.clearRect(0, 0, W, this.height);
      // axis: step numbers
      g.fillStyle = "#f8fafc"; g.fillRect(0, 0, W, axisH);
      g.strokeStyle = "#e5e7eb"; g.fillStyle = "#6b7280"; g.font = "11px system-ui, sans-serif";
      const raw = (x1 - x0) / Math.max(1, W / 90), mag = Math.pow(10, Math.floor(Math.log10(raw)));
      const tick = Math.max(1, [1, 2, 5, 10].map((m) => m * mag).find((t) => t >= raw) || raw);
      g.beginPath();
      for (let t = Math.ceil(x0 / tick) * tick; t <= x1; t += tick) {
        const px = (t - x0) * scale;
        g.moveTo(px + 0.5, axisH - 5); g.lineTo(px + 0.5, this.height);
        g.fillText(String(Math.round(t)), px + 3, 14);
      }
      g.stroke();
      g.font = "12px system-ui, sans-serif"; g.textBaseline = "middle";
      const match = this.match;
      for (let d = 0; d < run.rows.length; d++) {
        const row = run.rows[d], ends = run.rowEnds[d], y = axisH + d * rowH;
        let k = bsearch(ends, x0);
        while (k < row.length) {
          const s = row[k], a = sp.start[s];
          if (a >= x1) break;
          const px0 = (a - x0) * scale, px1 = (sp.end[s] - x0) * scale;
          const nm = run.names[sp.name[s]], h = hue(nm);
          const dim = match && !match.has(sp.name[s]);
          g.fillStyle = sp.kind[s]
            ? `hsl(${h}, 30%, ${dim ? 93 : 78}%)`
            : `hsl(${h}, ${dim ? 15 : 62}%, ${dim ? 92 : 72}%)`;
          if (px1 - px0 < 1) {
            // Thinner than a pixel: draw this pixel column once, then jump past it (a
            // zoomed-out 20,000-step run costs one rectangle per column, not per span).
            const col = Math.floor(px0);
            g.fillRect(col, y + 1, 1, rowH - 2);
            k = Math.max(k + 1, bsearch(ends, x0 + (col + 1) / scale));
            continue;
          }
          const left = Math.max(px0, -2), width = Math.min(px1, W + 2) - left;
          g.fillRect(left, y + 1, width - (width > 3 ? 1 : 0), rowH - 2);
          if (width > 36) {
            g.fillStyle = dim ? "#9ca3af" : "#111827";
            g.save(); g.beginPath(); g.rect(left, y, width - 2, rowH); g.clip();
            g.fillText(nm, left + 4, y + rowH / 2 + 1);
            g.restore();
          }
          k++;
        }
      }
      const line = (i, colour, w) => {
        if (i < 0 || i + 1 < x0 || i > x1) return;
        const px0 = (i - x0) * scale, pw = Math.max(2, scale);
        g.fillStyle = colour; g.fillRect(px0, axisH, pw, this.height - axisH);
        g.fillRect(px0 - w, axisH - 4, pw + 2 * w, 4);
      };
      line(this.marker, "rgba(220, 38, 38, .35)", 2);
      line(this.selected, "rgba(37, 99, 235, .22)", 1);
    }
  }

  // ------------------------------------------------------------------ virtual tables
  class VTable {
    // cols: [[header, className]]; cells(i) -> [text...]; rowClass(i) -> extra class names
    constructor(parent, n, cols, cells, opts) {
      this.n = n; this.cells = cells; this.opts = opts || {};
      this.box = el("div", { class: "vtable " + (this.opts.cls || ""), tabindex: "0" });
      this.box.append(el("div", { class: "head" }, cols.map(([h]) => el("span", { text: h }))));
      this.cols = cols;
      this.body = el("div", { class: "rows" });
      this.body.style.height = (n * ROW) + "px";
      this.box.append(this.body);
      parent.append(this.box);
      this.pool = new Map();
      this.selected = -1;
      this.pending = false;
      this.box.addEventListener("scroll", () => this.schedule());
      this.box.addEventListener("click", (e) => {
        const r = e.target.closest(".vrow");
        if (r && this.opts.onSelect) this.opts.onSelect(Number(r.dataset.step));
      });
      new ResizeObserver(() => this.render()).observe(this.box);
      this.render();
    }
    schedule() {
      if (this.pending) return;
      this.pending = true;
      requestAnimationFrame(() => { this.pending = false; this.render(); });
    }
    render() {
      const top = this.box.scrollTop, h = this.box.clientHeight || 400;
      const first = Math.max(0, Math.floor(top / ROW) - 8);
      const last = Math.min(this.n, Math.ceil((top + h) / ROW) + 8);
      // Rows that left the window are reused for those that entered it: scrolling
      // rewrites a few text nodes instead of building elements.
      const free = [];
      for (const [i, r] of this.pool) if (i < first || i >= last) { free.push(r); this.pool.delete(i); }
      for (let i = first; i < last; i++) {
        if (this.pool.has(i)) continue;
        let r = free.pop();
        if (!r) {
          r = el("div", { class: "vrow" }, this.cols.map(([, c]) => el("span", { class: c || "" })));
          this.body.append(r);
        }
        r.dataset.step = String(i);
        this.cells(i).forEach((t, k) => { const c = r.children[k]; c.textContent = t; c.title = t; });
        r.style.top = (i * ROW) + "px";
        r.hidden = false;
        this.decorate(r, i);
        this.pool.set(i, r);
      }
      for (const r of free) { r.hidden = true; r.className = "vrow"; delete r.dataset.step; }
    }
    decorate(r, i) {
      r.classList.toggle("sel", i === this.selected);
      const extra = this.opts.rowClass ? this.opts.rowClass(i) : "";
      for (const c of ["match", "diverge", "differ"]) r.classList.toggle(c, extra.includes(c));
    }
    refresh() { for (const [i, r] of this.pool) this.decorate(r, i); }
    select(i) {
      this.selected = i;
      this.refresh();
      const top = i * ROW, h = this.box.clientHeight - ROW;
      if (top < this.box.scrollTop || top + 2 * ROW > this.box.scrollTop + h)
        this.box.scrollTop = Math.max(0, top - h / 3);
      this.render();
    }
  }

  // ------------------------------------------------------------------ step details (Fig. 2)
  function valuesTable(vals, fields, cls) {
    if (!vals.length) return el("span", { class: "reason", text: "no values" });
    return el("table", { class: "vals " + (cls || "") }, vals.map((v, k) => {
      const f = fields[k] || ["#" + k, "", "real"];
      return el("tr", { class: "value" }, el("td", { class: "name", text: f[0] }),
        el("td", { class: "v", text: show(v, f[1]) }),
        el("td", { class: "name", text: typeof v === "number" && f[1] ? `${fmtG(v, 6)} ${f[1]}` : "" }));
    }));
  }
  function details(box, run, i) {
    box.replaceChildren();
    if (i < 0) { box.append(el("div", { class: "empty", text: "Select a step in the chart or the table." })); return; }
    const stack = run.stackAt(i);
    const op = run.op(i), kind = run.opKind(i);
    box.append(el("h3", { text: `Step ${i} of ${run.n}` }),
      el("div", { class: "stack" }, "Call stack: ", stack.map((j, k) =>
        [k ? " › " : "", k === stack.length - 1 ? el("b", { text: run.skill(j) }) : run.skill(j)])),
      el("dl", {},
        el("dt", { text: "Active skill" }), el("dd", { class: "skill", text: run.skill(i) }),
        el("dt", { text: "Arguments" }), el("dd", { class: "args" }, valuesTable(run.values(i, "args"), run.fields(i, "args"), "args")),
        el("dt", { text: "Step counter" }), el("dd", { class: "cnt", text: String(run.S.cnt[i]) }),
        el("dt", { text: "Previous callee" }), el("dd", { class: "prev" },
          run.prev(i) === null ? "none (first step)" : run.prev(i)),
        el("dt", { text: "It returned" }), el("dd", { class: "ret" },
          run.prev(i) === null ? "-" : valuesTable(run.values(i, "ret"), run.fields(i, "ret"), "ret")),
        el("dt", { text: "Operation chosen" }), el("dd", { class: "op" },
          op === null ? "return" : op, el("span", { class: "badge " + kind, text: kind })),
        el("dt", { text: op === null ? "Returned values" : "Its arguments" }),
        el("dd", { class: "opargs" }, valuesTable(run.values(i, "op"), run.fields(i, "op"), "opargs"))));
    const fr = run.frameAt(i);
    if (fr) {
      box.append(el("img", { class: "frame", src: fr.src, alt: `frame at step ${fr.step}` }),
        el("div", { class: "caption", text: `frame ${fr.index + 1} of ${run.frames.steps.length}: the world as step ${fr.step}` +
          (fr.step === i ? " sees it" : ` saw it (no action since)`) }));
    } else if (run.frames === null) {
      box.append(el("div", { class: "caption", text: "no frames recorded (hsl run --trace DIR --frames)" }));
    }
  }

  // ------------------------------------------------------------------ timeline tab
  const runs = (DATA.runs || []).map((d, k) => new Run(d, k));

  function outcomeLine(run) {
    const o = run.outcome || {};
    return el("div", { class: "summary" },
      el("b", { text: `${run.program} / ${run.task}` }), ` on ${run.robot}, seed ${run.seed ?? "-"}, teacher ${run.teacher || "-"}: `,
      el("span", { class: o.success ? "ok" : "fail", text: o.success ? "success" : "failure" }),
      `, ${run.n} skill steps, ${o.actions ?? "?"} actions` + (o.sim_time !== undefined ? `, ${o.sim_time} s simulated` : "") +
      (o.error ? ` — error: ${o.error}` : ""));
  }

  function stepCells(run) {
    return (i) => [String(i), "\u2002".repeat(run.S.depth[i]) + run.activeText(i), String(run.S.cnt[i]),
      run.prevText(i), run.opText(i)];
  }
  const STEP_COLS = [["#", "num"], ["Active skill (arguments)", "active"], ["Step", "num"],
    ["Prev. callee (returns)", "ret"], ["Operation (arguments)", "opcol act"]];

  function timelineTab(tab) {
    let run = null, flame = null, table = null, selected = -1, match = null;
    const pick = el("select", { id: "run-select", "aria-label": "run" },
      runs.map((r, k) => el("option", { value: String(k), text: r.label() })));
    const search = el("input", { type: "search", id: "search", placeholder: "Search skill or action…" });
    const count = el("span", { class: "summary", id: "search-count" });
    const head = el("div", {});
    const chart = el("div", { class: "card", id: "timeline" });
    const tablebox = el("div", {});
    const side = el("div", { class: "card details", id: "details" });
    tab.append(el("div", { class: "toolbar" }, el("label", { text: "Run" }), pick,
      search, el("button", { class: "small", text: "Next match", onclick: () => nextMatch(1) }), count,
      el("span", { class: "grow" }),
      el("button", { class: "small", text: "Zoom in", onclick: () => flame.zoom(0.6) }),
      el("button", { class: "small", text: "Zoom out", onclick: () => flame.zoom(1 / 0.6) }),
      el("button", { class: "small", text: "Fit", onclick: () => flame.fit() })),
      head, chart, el("div", { class: "split" }, tablebox, side));

    function select(i) {
      selected = clamp(i, 0, run.n - 1);
      flame.selected = selected; flame.reveal(selected); flame.draw();
      table.select(selected);
      details(side, run, selected);
    }
    function applySearch() {
      const q = search.value.trim().toLowerCase();
      match = q ? new Set(run.names.map((nm, k) => [nm.toLowerCase(), k]).filter(([nm]) => nm.includes(q)).map(([, k]) => k)) : null;
      flame.match = match; flame.draw();
      table.refresh();
      if (!match) { count.textContent = ""; return; }
      const sp = run.spans;
      let c = 0;
      for (let s = 0; s < sp.start.length; s++) if (match.has(sp.name[s])) c++;
      count.textContent = `${c} activation${c === 1 ? "" : "s"} of ${[...match].map((k) => run.names[k]).join(", ") || "nothing"}`;
    }
    function nextMatch(dir) {
      if (!match) return;
      const sp = run.spans;
      let best = -1;
      for (let s = 0; s < sp.start.length; s++) {
        if (!match.has(sp.name[s])) continue;
        const a = sp.start[s];
        if (a > selected && (best < 0 || a < best)) best = a;
      }
      if (best < 0) for (let s = 0; s < sp.start.length; s++) if (match.has(sp.name[s])) { best = sp.start[s]; break; }
      if (best >= 0) select(best);
    }
    function show_(k) {
      run = runs[k];
      head.replaceChildren(outcomeLine(run));
      chart.replaceChildren(); tablebox.replaceChildren();
      flame = new Flame(chart, run, { onSelect: select });
      table = new VTable(tablebox, run.n, STEP_COLS, stepCells(run), {
        cls: "steps", onSelect: select,
        rowClass: (i) => (match && match.has(run.S.skill[i]) ? "match" : "") });
      selected = -1;
      details(side, run, -1);
      applySearch();
      if (run.n) select(0);
    }
    // For benchmarks and tests: the timeline's live parts.
    window.hslTimeline = { get flame() { return flame; }, get table() { return table; }, select };
    pick.addEventListener("change", () => show_(Number(pick.value)));
    search.addEventListener("input", applySearch);
    search.addEventListener("keydown", (e) => { if (e.key === "Enter") { e.preventDefault(); nextMatch(1); } });
    document.addEventListener("keydown", (e) => {
      if (tab.hidden || e.target.matches("input, select, textarea")) return;
      if (e.key === "ArrowRight" || e.key === "j") { select(selected + 1); e.preventDefault(); }
      else if (e.key === "ArrowLeft" || e.key === "k") { select(selected - 1); e.preventDefault(); }
      else if (e.key === "/") { search.focus(); e.preventDefault(); }
    });
    show_(0);
  }

  // ------------------------------------------------------------------ compare tab
  function sameChoice(a, b, i) {
    return a.skill(i) === b.skill(i) && a.op(i) === b.op(i) && a.S.depth[i] === b.S.depth[i];
  }
  // The first step where the two runs choose differently, or -1 when they never do.
  function divergence(a, b) {
    const n = Math.min(a.n, b.n);
    for (let i = 0; i < n; i++) if (!sameChoice(a, b, i)) return i;
    return a.n === b.n ? -1 : n;
  }
  // Per skill: steps matched by (k-th activation of the skill, step counter), and how many
  // of them chose the same operation; robust to the runs drifting apart in time.
  function agreement(a, b) {
    const keyed = (r) => {
      const seen = new Map(), out = new Map();
      for (let i = 0; i < r.n; i++) {
        const sk = r.skill(i);
        if (r.S.cnt[i] === 0) seen.set(sk, (seen.get(sk) || 0) + 1);
        out.set(`${sk}\u0000${seen.get(sk) || 0}\u0000${r.S.cnt[i]}`, r.op(i));
      }
      return out;
    };
    const ka = keyed(a), kb = keyed(b), per = new Map();
    for (const [k, op] of ka) {
      const sk = k.split("\u0000")[0];
      const e = per.get(sk) || { skill: sk, compared: 0, same: 0, onlyA: 0, onlyB: 0 };
      if (kb.has(k)) { e.compared++; if (kb.get(k) === op) e.same++; } else e.onlyA++;
      per.set(sk, e);
    }
    for (const k of kb.keys()) if (!ka.has(k)) {
      const sk = k.split("\u0000")[0];
      const e = per.get(sk) || { skill: sk, compared: 0, same: 0, onlyA: 0, onlyB: 0 };
      e.onlyB++; per.set(sk, e);
    }
    return [...per.values()].sort((x, y) => x.skill.localeCompare(y.skill));
  }
  function choiceText(r, i) {
    if (i >= r.n) return "nothing (the run had ended)";
    return `${r.skill(i)} at its step ${r.S.cnt[i]} chose ${r.opText(i)}`;
  }

  function compareTab(tab) {
    const opts = () => runs.map((r, k) => el("option", { value: String(k), text: r.label() }));
    const sa = el("select", { id: "cmp-a", "aria-label": "run A" }, opts());
    const sb = el("select", { id: "cmp-b", "aria-label": "run B" }, opts());
    sb.value = "1";
    const body = el("div", {});
    tab.append(el("div", { class: "toolbar" }, el("label", { text: "A" }), sa, el("label", { text: "B" }), sb), body);
    function render() {
      const a = runs[Number(sa.value)], b = runs[Number(sb.value)];
      body.replaceChildren();
      const div = divergence(a, b);
      const n = Math.max(a.n, b.n);
      const banner = el("div", { class: "divergence" + (div < 0 ? " same" : ""), id: "divergence",
        "data-step": String(div) });
      if (div < 0) banner.append(el("b", { text: "The two runs choose the same operation at every step." }));
      else banner.append(el("b", { text: `First different choice at step ${div}.` }), el("br"),
        `A: ${choiceText(a, div)}`, el("br"), `B: ${choiceText(b, div)}`);
      const charts = el("div", { class: "card" });
      const pairBox = el("div", {});
      const da = el("div", { class: "card details" }), db = el("div", { class: "card details" });
      const agree = agreement(a, b);
      const agreeTable = el("table", { class: "grid", id: "agreement" },
        el("tr", {}, ["Skill", "Steps compared", "Same operation", "Agreement", "Only in A", "Only in B"].map((h) => el("th", { text: h }))),
        agree.map((e) => {
          const pct = e.compared ? e.same / e.compared : 0;
          const bar = el("span", { class: "bar" + (pct < 1 ? " over" : "") }, el("i"));
          bar.firstChild.style.width = (100 * pct).toFixed(1) + "%";
          return el("tr", { "data-skill": e.skill }, el("td", { text: e.skill }), el("td", { text: String(e.compared) }),
            el("td", { text: String(e.same) }), el("td", {}, bar, e.compared ? `${(100 * pct).toFixed(0)}%` : "-"),
            el("td", { text: String(e.onlyA) }), el("td", { text: String(e.onlyB) }));
        }));
      body.append(banner, charts, el("div", { class: "card" }, el("h2", { text: "Side by side" }), pairBox),
        el("div", { class: "pairdetails" }, da, db),
        el("div", { class: "card" }, el("h2", { text: "Agreement per skill" }), agreeTable));
      let fa, fb, table;
      const select = (i) => {
        i = clamp(i, 0, n - 1);
        for (const f of [fa, fb]) { f.selected = i; f.reveal(i); f.draw(); }
        table.select(i);
        details(da, a, i < a.n ? i : -1); details(db, b, i < b.n ? i : -1);
        da.prepend(el("div", { class: "badge", text: "A: " + a.name })); db.prepend(el("div", { class: "badge", text: "B: " + b.name }));
      };
      fa = new Flame(charts, a, { title: "A: " + a.name, onSelect: select });
      fb = new Flame(charts, b, { title: "B: " + b.name, onSelect: select });
      fa.peers = [fb]; fb.peers = [fa];
      fa.marker = fb.marker = div;
      const cell = (r, i, f) => (i < r.n ? f(i) : "");
      table = new VTable(pairBox, n, [["#", "num"], ["A: active skill", "active"], ["B: active skill", "active"],
        ["A: operation", "opcol"], ["B: operation", "opcol"]], (i) => [String(i),
        cell(a, i, (j) => "\u2002".repeat(a.S.depth[j]) + a.activeText(j)), cell(b, i, (j) => "\u2002".repeat(b.S.depth[j]) + b.activeText(j)),
        cell(a, i, (j) => a.opText(j)), cell(b, i, (j) => b.opText(j))], {
        cls: "pair", onSelect: select,
        rowClass: (i) => (i === div ? "diverge" : (i >= Math.min(a.n, b.n) || !sameChoice(a, b, i)) ? "differ" : "") });
      if (div >= 0) {
        if (n > 120) fa.setView(div - 40, div + 40);
        select(div);
      } else select(0);
    }
    sa.addEventListener("change", render); sb.addEventListener("change", render);
    render();
  }

  // ------------------------------------------------------------------ learning tab
  function reportTable(rep) {
    return el("table", { class: "grid report", "data-name": rep.name },
      el("tr", {}, ["Skill", "Model chosen", "Data", "Demos", "Operations right", "Held-out error vs tolerance", "Validated"].map((h) => el("th", { text: h }))),
      rep.skills.map((s) => el("tr", { "data-skill": s.skill },
        el("td", {}, s.skill, el("span", { class: "badge", text: s.hole ? "hole" : "coded" })),
        el("td", { text: s.family ? (s.spec && s.spec !== s.family ? `${s.family} (of ${s.spec})` : s.family) : "-" }),
        el("td", { text: s.mode || "-" }),
        el("td", { text: s.new_demos === null || s.new_demos === undefined ? "-" : String(s.new_demos) + (s.past_demos ? ` + ${s.past_demos} past` : "") }),
        el("td", { text: s.op_accuracy === null ? "-" : (100 * s.op_accuracy).toFixed(1) + "%" }),
        el("td", {}, s.columns.length ? s.columns.map((c) => {
          const ok = c.rmse !== null && c.tolerance !== null && c.rmse <= c.tolerance;
          const ratio = c.rmse !== null && c.tolerance ? c.rmse / c.tolerance : 0;
          const bar = el("span", { class: "bar" + (ok ? "" : " over") }, el("i"), el("span", { class: "tol" }));
          bar.children[0].style.width = Math.min(100, 50 * ratio).toFixed(1) + "%";
          bar.children[1].style.left = "50%";
          return el("div", { class: "col" }, bar, `${c.name} ${c.rmse === null ? "-" : show(c.rmse, c.unit)} ${ok ? "≤" : ">"} ${c.tolerance === null ? "-" : show(c.tolerance, c.unit)}`);
        }) : "-"),
        el("td", {}, el("span", { class: s.validated ? "ok" : "fail", text: s.validated ? "yes" : "NO" }),
          s.reason ? el("div", { class: "reason", text: s.reason }) : null))));
  }
  const PALETTE = ["#2563eb", "#dc2626", "#16a34a", "#d97706", "#7c3aed", "#0891b2", "#db2777"];
  function curveChart(c) {
    const W = 640, H = 300, L = 48, R = 16, T = 14, B = 40;
    const xs = c.series.flatMap((s) => s.points.map((p) => p[0]));
    const xmax = Math.max(1, ...xs), ymax = Math.max(1, c.skills, ...c.series.flatMap((s) => s.points.map((p) => p[1])));
    const X = (x) => L + (x / xmax) * (W - L - R), Y = (y) => H - B - (y / ymax) * (H - T - B);
    const g = svg("svg", { class: "chart", viewBox: `0 0 ${W} ${H}`, width: W, height: H, role: "img",
      "aria-label": c.title });
    const grid = svg("g", { class: "grid" });
    const ystep = ymax <= 10 ? 1 : Math.ceil(ymax / 10);
    for (let y = 0; y <= ymax; y += ystep) {
      grid.append(svg("line", { x1: L, x2: W - R, y1: Y(y), y2: Y(y) }));
      g.append(svg("text", { x: L - 8, y: Y(y) + 4, "text-anchor": "end", text: String(y) }));
    }
    const xstep = xmax <= 12 ? 1 : Math.ceil(xmax / 10 / 5) * 5;
    for (let x = 0; x <= xmax; x += xstep) g.append(svg("text", { x: X(x), y: H - B + 16, "text-anchor": "middle", text: String(x) }));
    g.prepend(grid);
    g.append(svg("line", { class: "axis", x1: L, x2: W - R, y1: Y(0), y2: Y(0) }),
      svg("text", { x: (L + W - R) / 2, y: H - 6, "text-anchor": "middle", text: "demonstrations" }),
      svg("text", { x: 12, y: (T + H - B) / 2, transform: `rotate(-90 12 ${(T + H - B) / 2})`, "text-anchor": "middle", text: "skills validated" }));
    if (c.skills) g.append(svg("line", { x1: L, x2: W - R, y1: Y(c.skills), y2: Y(c.skills), stroke: "#111827", "stroke-dasharray": "4 4" }));
    c.series.forEach((s, k) => {
      const pts = s.points.map((p) => `${X(p[0]).toFixed(1)},${Y(p[1]).toFixed(1)}`).join(" ");
      g.append(svg("polyline", { points: pts, fill: "none", stroke: PALETTE[k % PALETTE.length], "stroke-width": 2 }));
    });
    const legend = el("div", { class: "legend" }, c.series.map((s, k) => {
      const i = el("i"); i.style.background = PALETTE[k % PALETTE.length];
      const needed = s.mean === null ? "not every skill validated" : `${s.mean.toFixed(1)}${s.sem !== null ? " ± " + s.sem.toFixed(1) : ""} demonstrations needed`;
      return el("span", {}, i, `${s.label}: ${needed}` + (s.success !== undefined && s.success !== null ? `, success ${(100 * s.success).toFixed(0)}%` : ""));
    }));
    return el("div", { class: "card curve" }, el("h2", { text: c.title }), g, legend);
  }
  function learningTab(tab) {
    if (DATA.tasks && DATA.tasks.length) {
      tab.append(el("div", { class: "card" }, el("h2", { text: "Tasks on the learning server" }),
        el("table", { class: "grid", id: "tasks" }, el("tr", {}, ["Task", "Sketch", "Robot", "Demonstrations", "Training", "Policy", "Skills learned"].map((h) => el("th", { text: h }))),
          DATA.tasks.map((t) => el("tr", { "data-task": t.name }, el("td", { text: t.name }), el("td", { text: `${t.program} / ${t.program_task}` }),
            el("td", { text: t.robot || "-" }), el("td", { text: String(t.demos) + (t.shown < t.demos ? ` (latest ${t.shown} shown)` : "") }),
            el("td", { text: t.state + (t.trained_on !== null ? `, trained on ${t.trained_on}` : "") }),
            el("td", { text: t.policy_version ? "version " + t.policy_version : "none yet" }),
            el("td", {}, el("span", { class: t.all_learned ? "ok" : "fail", text: `${t.learned} of ${t.skills}` })))))));
    }
    for (const rep of DATA.reports || []) tab.append(el("div", { class: "card" }, el("h2", { text: rep.name }), reportTable(rep)));
    for (const c of DATA.curves || []) tab.append(curveChart(c));
  }

  // ------------------------------------------------------------------ tabs
  function start() {
    const nav = document.getElementById("tabs"), mainEl = document.getElementById("main");
    document.getElementById("page-title").textContent = DATA.title || "";
    const tabs = [];
    const add = (id, label, make) => {
      const sec = el("section", { class: "tab", id: "tab-" + id, hidden: true });
      const b = el("button", { "data-tab": id, "aria-selected": "false", text: label, onclick: () => open(id) });
      nav.append(b); mainEl.append(sec);
      tabs.push({ id, sec, b, make, made: false });
    };
    const open = (id) => {
      for (const t of tabs) {
        const on = t.id === id;
        t.sec.hidden = !on; t.b.setAttribute("aria-selected", String(on));
        if (on && !t.made) { t.made = true; t.make(t.sec); }
      }
    };
    if (runs.length) add("timeline", "Timeline", timelineTab);
    if (runs.length > 1) add("compare", "Compare", compareTab);
    if ((DATA.reports || []).length || (DATA.curves || []).length || (DATA.tasks || []).length) add("learning", "Learning", learningTab);
    if (!tabs.length) mainEl.append(el("div", { class: "empty", text: "Nothing to show." }));
    for (const n of DATA.notes || []) mainEl.append(el("div", { class: "notes", text: n }));
    if (tabs.length) open(tabs[0].id);
    window.hslView = { open, ready: performance.now() };
    document.body.dataset.ready = "1";
  }
  start();
})();
