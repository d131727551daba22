// What the viewer's page and the teaching page both draw with (hsl.webpage inlines it into
// each): DOM and SVG building, names as plain keys, values as hsl.units.show writes them.

// Data keyed by names a file chose (skills, actions, units) has no prototype, so that a name
// like "constructor", "__proto__" or "toString" is only a key, never a built-in.
function byName(o) { return Object.assign(Object.create(null), o || {}); }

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
// A number as hsl.units.show writes it, without its unit.
function fmtNum(x) {
  if (Number.isInteger(x) && Math.abs(x) < 1e9) return String(x === 0 ? 0 : x);
  return fmtG(x, Math.abs(x) >= 1e-3 || x === 0 ? 4 : 3);
}
// A value as a person reads it: 0.012 m -> "1.2cm", 1.5708 rad -> "90°" (hsl.units.show).
// units: SI unit -> [display name, factor] (hsl.units.DISPLAY, by name); below zero in size a
// value shows as 0 (hsl.units.ZERO: rounding residue).
function showIn(units, zero, v, unit) {
  if (typeof v !== "number") return String(v);
  const [name, f] = units[unit || ""] || [unit || "", 1];
  return fmtNum(Math.abs(v) < zero ? 0 : v * f) + name;
}
