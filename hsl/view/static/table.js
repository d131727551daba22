// Virtual tables (only the rows in view exist) and the details of one step.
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
      // the SI value too, where it is shown in another unit (m as cm, rad as degrees)
      el("td", { class: "name", text: typeof v === "number" && f[1] && (UNITS[f[1]] || [f[1]])[0] !== f[1]
        ? `${fmtG(v, 6)} ${f[1]}` : "" }));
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

