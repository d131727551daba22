// The flame chart: the call stack over time on a canvas, zoom and pan.
// ------------------------------------------------------------------ flame chart
class Flame {
  constructor(parent, run, opts) {
    this.run = run;
    this.opts = Object.assign({ rowH: 20, axisH: 22, title: "" }, opts || {});
    this.wrap = el("div", { class: "flame" });
    this.canvas = el("canvas", { tabindex: "0", "aria-label": "flame chart of " + run.name });
    if (this.opts.title) this.wrap.append(el("div", { class: "label", text: this.opts.title }));
    this.wrap.append(this.canvas);
    parent.append(this.wrap);
    this.tip = document.getElementById("tip");
    this.extent = Math.max(1, this.opts.extent || run.n); // steps the x axis spans
    this.x0 = 0; this.x1 = this.extent;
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
    const n = this.extent, span = clamp(x1 - x0, Math.min(8, n), n);
    x0 = clamp(x0, 0, n - span);
    this.x0 = x0; this.x1 = x0 + span;
    this.draw();
    if (!fromPeer) for (const p of this.peers) p.setView(this.x0, this.x1, true);
  }
  fit() { this.setView(0, this.extent); }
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
        if (i >= 0 && i < this.extent && this.opts.onSelect) this.opts.onSelect(i);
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
      if (px + 40 < W) g.fillText(String(Math.round(t)), px + 3, 14); // no label cut at the edge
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
    if (this.marker >= 0 && this.marker + 1 >= x0 && this.marker <= x1) { // the divergence: red edges
      const px0 = (this.marker - x0) * scale, pw = Math.max(2, scale);
      g.fillStyle = "rgba(220, 38, 38, .12)"; g.fillRect(px0, axisH, pw, this.height - axisH);
      g.fillStyle = "#dc2626";
      g.fillRect(px0 - 1, axisH, 2, this.height - axisH); g.fillRect(px0 + pw - 1, axisH, 2, this.height - axisH);
      g.fillRect(px0 - 3, axisH - 5, pw + 6, 5);
    }
    line(this.selected, "rgba(37, 99, 235, .22)", 1);
  }
}

