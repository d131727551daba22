// The tabs, opened on first use.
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
