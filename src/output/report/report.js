// hddcal report: builds the page from the JSON in #hddcal-data with Chart.js (inlined above).
// When done it sets on <body>: data-status="rendered", data-charts (count), data-errors (count
// of script errors), and on each canvas data-points (data points given) and data-ink (pixels
// drawn), and data-height (page height, px), so that a headless browser can check that every plot rendered with data.
"use strict";
(function () {
  const errors = [];
  function reportError(msg) {
    errors.push(String(msg));
    document.body.dataset.errors = String(errors.length);
    const bar = document.getElementById("errors");
    if (bar) { bar.style.display = "block"; bar.textContent = "Report script error: " + errors.join("; "); }
  }
  window.addEventListener("error", (e) => reportError(e.message));

  const data = JSON.parse(document.getElementById("hddcal-data").textContent);
  const root = document.getElementById("report");
  const AXES = ["x", "y", "z"];
  const COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"];
  const charts = [];

  function el(tag, attrs, ...children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "class") e.className = v; else e.setAttribute(k, v);
    }
    for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
    return e;
  }
  const fmt = (v, d) => (v === null || v === undefined || Number.isNaN(v) ? "–" : Number(v).toFixed(d));

  // Deep merge of plain option objects (b wins).
  function merge(a, b) {
    const out = Object.assign({}, a);
    for (const [k, v] of Object.entries(b)) {
      const plain = v && typeof v === "object" && !Array.isArray(v) && typeof v !== "function";
      out[k] = plain && out[k] && typeof out[k] === "object" ? merge(out[k], v) : v;
    }
    return out;
  }

  // One chart: datasets of {label, points [{x,y}], line, color, ...}; axis titles.
  function chart(parent, title, xTitle, yTitle, datasets, caption, extra) {
    const box = el("div", { class: "box" });
    // square: the plot at one scale on both axes (a box as tall as it is wide; equal ranges given).
    if (extra && extra.square) { box.classList.add("square"); extra = Object.assign({}, extra); delete extra.square; }
    const canvas = el("canvas");
    box.append(canvas);
    const card = el("div", { class: "chart" }, el("h3", {}, title), box);
    if (caption) card.append(el("div", { class: "caption" }, caption));
    parent.append(card);
    const sets = datasets.map((d, i) => ({
      label: d.label,
      data: d.points,
      showLine: !!d.line,
      borderColor: d.color || COLORS[i % COLORS.length],
      backgroundColor: d.fill || d.color || COLORS[i % COLORS.length],
      pointRadius: d.line && !d.markers ? 0 : (d.radius || 3),
      pointStyle: d.style || "circle",
      borderWidth: d.line ? 1.5 : 1,
      borderDash: d.dash || [],
      order: d.line ? 1 : 0,
    }));
    const c = new Chart(canvas.getContext("2d"), {
      type: "scatter",
      data: { datasets: sets },
      options: merge({
        animation: false,
        responsive: true,
        maintainAspectRatio: false,
        plugins: { legend: { labels: { boxWidth: 10, font: { size: 11 } } } },
        scales: {
          x: { title: { display: true, text: xTitle } },
          y: { title: { display: true, text: yTitle } },
        },
      }, extra || {}),
    });
    canvas.dataset.points = String(sets.reduce((n, d) => n + d.data.length, 0));
    charts.push({ chart: c, canvas });
    return c;
  }

  function header() {
    root.append(el("div", { id: "errors" }));
    root.append(el("h1", {}, data.title));
    if (data.source) root.append(el("p", { class: "meta" }, "Recording: " + data.source));
    if (data.generated) root.append(el("p", { class: "meta" }, data.generated));
  }

  function calibrationTable(cal) {
    root.append(el("h2", {}, "Calibration (" + cal.method + ")"));
    const flags = el("ul", { class: "flags" });
    if (cal.flags.length === 0) flags.append(el("li", { class: "ok" }, "No quality flags."));
    for (const f of cal.flags) flags.append(el("li", {}, el("span", { class: "flag-code" }, f.code), " " + f.message));
    root.append(flags);

    const head = ["triad", "angle", "estimate (deg)", "±1σ (deg)"];
    if (cal.table1) head.push("Table 1 (deg)", "difference (deg)");
    const t = el("table", {}, el("tr", {}, ...head.map((h, i) => el("th", { class: i < 2 ? "name" : "" }, h))));
    for (const tr of cal.triads) {
      ["azimuth γ", "pitch δ", "roll ε"].forEach((name, a) => {
        const row = el("tr", {}, el("td", { class: "name" }, a === 0 ? tr.name : ""), el("td", { class: "name" }, name),
          el("td", {}, fmt(tr.angles_deg[a], 4)), el("td", {}, tr.sigma_deg ? fmt(tr.sigma_deg[a], 4) : "–"));
        if (cal.table1) {
          const diff = tr.angles_deg[a] - tr.table1_deg[a];
          row.append(el("td", {}, fmt(tr.table1_deg[a], 1)), el("td", {}, fmt(diff, 3)));
        }
        t.append(row);
      });
    }
    root.append(t);
    if (cal.table1) root.append(el("p", { class: "note" }, cal.table1_note +
      " Table 1 gives the angles to 0.1°; the paper claims 0.2° accuracy."));

    const t2 = el("table", {}, el("tr", {}, ...["triad", "unit", "offset x", "offset y", "offset z", "±1σ offset",
      "noise σ", "residual RMS", "field in W (x, y, z)", "|field|"].map((h, i) => el("th", { class: i < 2 ? "name" : "" }, h))));
    for (const tr of cal.triads) {
      const f = tr.field_W;
      t2.append(el("tr", {}, el("td", { class: "name" }, tr.name), el("td", { class: "name" }, tr.unit),
        ...tr.offset.map((o) => el("td", {}, fmt(o, 2))),
        el("td", {}, tr.offset_sigma ? tr.offset_sigma.map((v) => fmt(v, 2)).join(" / ") : "–"),
        el("td", {}, fmt(tr.noise_sigma, 3)), el("td", {}, fmt(tr.residual_rms, 3)),
        el("td", {}, f ? f.map((v) => fmt(v, 1)).join(", ") : "–"),
        el("td", {}, f ? fmt(Math.hypot(...f), 1) : "–")));
    }
    root.append(t2);
    const extra = [];
    if (cal.tilt_deg) extra.push(`turntable axis tilt (x, y): ${fmt(cal.tilt_deg[0], 4)}°, ${fmt(cal.tilt_deg[1], 4)}°`);
    extra.push(`solver: ${cal.solver.iterations} iterations, ${cal.solver.residuals} residuals, ${cal.solver.parameters} parameters`);
    root.append(el("p", { class: "note" }, extra.join("; ") + "."));
  }

  const pts = (xs, ys) => xs.map((x, i) => ({ x, y: ys[i] }));

  // The x axis of a turn plot: one full turn, ticks every 45°.
  function angleAxis(turn) {
    return { scales: { x: { min: 0, max: 360, ticks: { stepSize: 45 } } } };
  }

  function turns(list) {
    for (const turn of list) {
      const roll = turn.rotation === "roll";
      root.append(el("h2", {}, roll ? "Roll turn (paper Figs. 4–5)" : "Azimuth turn (paper Figs. 6–7)"));
      root.append(el("p", { class: "note" }, `Step angles: ${turn.angle_source}. ` + (roll
        ? "During a roll turn about the housing axis x the x component in H is constant; a misaligned triad sees part of y and z in its x."
        : "During an azimuth turn about the vertical the z component in H is constant (up to the turntable tilt); a misaligned triad sees part of x and y in its z.")));
      const grid = el("div", { class: "grid" });
      root.append(grid);
      const ax = turn.axis;
      const plane = [0, 1, 2].filter((i) => i !== ax);
      for (const tr of turn.triads) {
        const a = tr.steps.angle_deg;
        const o = tr.offset[ax];
        const sets = [
          { label: `raw ${AXES[ax]} − offset`, points: pts(a, tr.steps.raw.map((v) => v[ax] - o)), color: COLORS[3], style: "crossRot", radius: 4 },
          { label: `corrected ${AXES[ax]} (H)`, points: pts(a, tr.steps.corrected.map((v) => v[ax])), color: COLORS[2] },
        ];
        if (tr.curve) {
          const c = tr.curve;
          sets.push({ label: "model, raw − offset", points: pts(c.angle_deg, c.raw.map((v) => v[ax] - o)), color: COLORS[3], line: true, dash: [4, 3] });
          sets.push({ label: "expected in H", points: pts(c.angle_deg, c.expected_H.map((v) => v[ax])), color: COLORS[2], line: true });
        }
        chart(grid, `${tr.name}: ${AXES[ax]} component (axis of the turn)`, `${turn.rotation} angle (deg)`, tr.unit, sets,
          tr.curve ? "" : "No expected curve: the paper's method estimates no field in W, and the general model's roll groups each have their own pointing.", angleAxis(turn));
        const sets2 = [];
        plane.forEach((p, i) => {
          sets2.push({ label: `corrected ${AXES[p]} (H)`, points: pts(a, tr.steps.corrected.map((v) => v[p])), color: COLORS[i] });
          if (tr.curve) sets2.push({ label: `expected ${AXES[p]}`, points: pts(tr.curve.angle_deg, tr.curve.expected_H.map((v) => v[p])), color: COLORS[i], line: true });
        });
        chart(grid, `${tr.name}: ${AXES[plane[0]]} and ${AXES[plane[1]]} in H`, `${turn.rotation} angle (deg)`, tr.unit, sets2, "", angleAxis(turn));
      }
    }
  }

  function nonlinearity(list) {
    root.append(el("h2", {}, "Non-linearity per axis"));
    root.append(el("p", { class: "note" }, "The correction N(v) the general model fitted to each axis (Legendre terms, chosen by " +
      "cross-validation over the roll groups), over the full scale ±s, with its 2σ band; the marks at the bottom are the " +
      "recording's offset-free readings on that axis. A triad with a cross-coupling (u_i += s e_i x_i x_p, x = v / s, p the " +
      "partner axis) also shows the whole correction u − v at each of the recording's shots: it depends on the partner's reading too."));
    const grid = el("div", { class: "grid" });
    root.append(grid);
    for (const tr of list)
      tr.axes.forEach((ax, a) => {
        const upper = ax.v.map((v, i) => ({ x: v, y: ax.correction[i] + ax.band[i] }));
        const lower = ax.v.map((v, i) => ({ x: v, y: ax.correction[i] - ax.band[i] }));
        const lo = Math.min(...lower.map((p) => p.y));
        const sets = [
          { label: "N(v)", points: pts(ax.v, ax.correction), color: COLORS[a], line: true },
          { label: "±2σ", points: upper, color: "#999", line: true, dash: [3, 3] },
          { label: "", points: lower, color: "#999", line: true, dash: [3, 3] },
          { label: "readings", points: ax.readings.map((v) => ({ x: v, y: lo })), color: "#444", style: "line", radius: 4 },
        ];
        if (tr.cross) sets.push({ label: "u − v at the shots", points: pts(ax.readings, ax.total), color: COLORS[3], radius: 3 });
        const cross = tr.cross ? ` Cross-coupling with ${tr.cross[a].partner}: e = ${fmt(tr.cross[a].e * 1e3, 3)} ± ${fmt(tr.cross[a].sigma * 1e3, 3)} ‰.` : "";
        chart(grid, `${tr.name} ${AXES[a]}: non-linearity (degree ${tr.degree}${tr.cross ? ", cross-coupling" : ""})`, `v = m − o (${tr.unit})`, `N(v) (${tr.unit})`, sets,
          `u = v + N(v), s = ${fmt(tr.scale, 1)} ${tr.unit}.${cross}`, { plugins: { legend: { labels: { filter: (item) => item.text !== "" } } } });
      });
  }

  function thermal(th) {
    root.append(el("h2", {}, "Temperature"));
    root.append(el("p", { class: "note" }, `Each triad's offset drift w(T) and sensitivity k(T) − 1 per axis, fitted to the thermal ` +
      `recording (${fmt(th.min_c, 1)} … ${fmt(th.max_c, 1)} °C; the curves run a tenth beyond it, where they extrapolate) ` +
      `relative to T_ref = ${fmt(th.reference_c, 1)} °C, with the 2σ band of the coefficients' covariance; and each chamber ` +
      `shot's corrected magnitude, less its mean, before and after the compensation. ` + th.notes.join(" ")));
    const grid = el("div", { class: "grid" });
    root.append(grid);
    const band = (label, T, q) => {
      const sets = [];
      q.forEach((ax, a) => {
        sets.push({ label: `${AXES[a]}`, points: pts(T, ax.value), color: COLORS[a], line: true });
        sets.push({ label: a === 0 ? "±2σ" : "", points: pts(T, ax.value.map((v, i) => v + ax.band[i])), color: COLORS[a], line: true, dash: [3, 3] });
        sets.push({ label: "", points: pts(T, ax.value.map((v, i) => v - ax.band[i])), color: COLORS[a], line: true, dash: [3, 3] });
      });
      return sets;
    };
    const legend = { plugins: { legend: { labels: { filter: (item) => item.text !== "" } } } };
    for (const tr of th.triads) {
      if (tr.offset) chart(grid, `${tr.name}: offset drift (degree ${tr.offset_degree})`, "temperature (°C)", `w (${tr.unit})`, band("w", tr.temperature_c, tr.offset), "", legend);
      if (tr.sensitivity_ppm) chart(grid, `${tr.name}: sensitivity (degree ${tr.sensitivity_degree})`, "temperature (°C)", "k − 1 (ppm)", band("k", tr.temperature_c, tr.sensitivity_ppm), "", legend);
      if (tr.magnitude) chart(grid, `${tr.name}: chamber shots' |f| − mean`, "temperature (°C)", tr.unit, [
        { label: "uncompensated", points: pts(tr.magnitude.temperature_c, tr.magnitude.raw), color: COLORS[3], radius: 2.5 },
        { label: "compensated", points: pts(tr.magnitude.temperature_c, tr.magnitude.compensated), color: COLORS[2], radius: 2.5 },
      ], tr.offset || tr.sensitivity_ppm ? "" : "No drift: no term lowered the held-out residual.");
    }
  }

  function certificate(c) {
    root.append(el("h2", {}, "Calibration certificate"));
    const rows = [["unit", c.unit], ["record", String(c.record)], ["date", c.date], ["method", c.method],
      ["procedure (SHA-256)", c.procedure_sha256],
      ["temperature", c.temperature_c === null ? "not recorded" : fmt(c.temperature_c, 1) + " °C"],
      ["flags", c.flags.length ? c.flags.join(", ") : "none"]];
    root.append(el("table", {}, ...rows.map((r) => el("tr", {}, el("th", {}, r[0]), el("td", {}, r[1])))));
  }

  function history(c) {
    root.append(el("h2", {}, "History of the unit's angles"));
    root.append(el("p", { class: "note" }, `Each misalignment angle over the unit's ${c.history.length ? c.history[0].value.length : 0} ` +
      `calibrations in the order stored, with its ±2σ band; record ${c.record} (this certificate) is marked.`));
    const grid = el("div", { class: "grid" });
    root.append(grid);
    const legend = { plugins: { legend: { labels: { filter: (item) => item.text !== "" } } } };
    for (const h of c.history) {
      const x = h.record;
      const at = x.indexOf(c.record);
      chart(grid, h.name, "record", `${h.name} (${h.unit})`, [
        { label: "value", points: pts(x, h.value), line: true, markers: true, color: COLORS[0] },
        { label: "±2σ", points: pts(x, h.value.map((v, i) => v + 2 * h.sigma[i])), line: true, dash: [3, 3], color: COLORS[0] },
        { label: "", points: pts(x, h.value.map((v, i) => v - 2 * h.sigma[i])), line: true, dash: [3, 3], color: COLORS[0] },
        { label: "this record", points: at >= 0 ? [{ x: x[at], y: h.value[at] }] : [], color: COLORS[3], radius: 6, style: "rectRot" },
      ], "", merge(legend, { scales: { x: { ticks: { precision: 0 } } } }));
    }
  }

  function residuals(res) {
    root.append(el("h2", {}, "Residuals per step"));
    if (!res.available) { root.append(el("p", { class: "note" }, "No residuals: " + res.note)); return; }
    root.append(el("p", { class: "note" }, `Whitened residuals (measured − model) / σ per component, σ the triad's noise estimate. ` +
      `Steps with |r|/σ > ${res.threshold_sigma} are marked as outliers: ${res.outliers} found.`));
    const grid = el("div", { class: "grid" });
    root.append(grid);
    for (const tr of res.triads) {
      const seq = tr.steps.map((_, i) => i);
      const sets = AXES.map((axis, a) => ({ label: axis, points: pts(seq, tr.steps.map((s) => s.r[a])), color: COLORS[a], radius: 2.5 }));
      const out = tr.steps.map((s, i) => ({ s, i })).filter((e) => e.s.outlier);
      sets.push({ label: "outlier |r|/σ", points: out.map((e) => ({ x: e.i, y: e.s.norm })), color: COLORS[3], style: "triangle", radius: 7 });
      const n = seq.length - 1;
      sets.push({ label: `±${res.threshold_sigma}σ`, points: [{ x: 0, y: res.threshold_sigma }, { x: n, y: res.threshold_sigma }], color: "#888", line: true, dash: [2, 2] });
      sets.push({ label: "", points: [{ x: 0, y: -res.threshold_sigma }, { x: n, y: -res.threshold_sigma }], color: "#888", line: true, dash: [2, 2] });
      const rollSteps = tr.steps.filter((s) => s.rotation === "roll").length;
      const names = out.map((e) => `${e.s.rotation} ${e.s.index}${e.s.line ? " (line " + e.s.line + ")" : ""}`);
      chart(grid, `${tr.name}: residuals (σ = ${fmt(tr.sigma, 3)} ${tr.unit})`, `step (roll 0–${rollSteps - 1}, then azimuth)`, "r / σ", sets,
        names.length ? "Outliers: " + names.join(", ") : "No outliers.",
        { scales: { x: { min: 0, max: n } }, plugins: { legend: { labels: { filter: (item) => item.text !== "" } } } });
    }
  }

  function tracking(t) {
    root.append(el("h2", {}, "Tracking: " + t.title + " (paper Figs. 3 and 8)"));
    const grid = el("div", { class: "grid" });
    root.append(grid);
    const sets = t.series.map((s, i) => ({ label: s.name, points: pts(s.range_m, s.value_m), color: COLORS[[3, 1, 2, 0, 4][i % 5]], radius: 2.5 }));
    t.series.forEach((s, i) => {
      if (!s.sigma_m || !s.sigma_m.length) return;
      const band = s.range_m.map((r, k) => ({ x: r, y: 2 * s.sigma_m[k] })).sort((a, b) => a.x - b.x);
      sets.push({ label: s.name + ": 2σ", points: band, line: true, markers: false, color: COLORS[[3, 1, 2, 0, 4][i % 5]], dash: [4, 3] });
    });
    chart(grid, t.value_label + " against range", "range (m)", t.value_label + ", log scale", sets, "",
      { scales: { y: { type: "logarithmic" } } });
    const pos = [{ label: "located (corrected)", points: t.positions_N.map((p) => ({ x: p[1], y: p[0] })), color: COLORS[2], radius: 3 }];
    if (t.truth_N.length) pos.push({ label: "truth", points: t.truth_N.map((p) => ({ x: p[1], y: p[0] })), color: "#222", style: "crossRot", radius: 5 });
    pos.push({ label: "unit", points: [{ x: 0, y: 0 }], color: COLORS[3], style: "rectRot", radius: 7 });
    (t.ellipses || []).forEach((e, i) => pos.push({ label: i === 0 ? "95 % ellipse" : "", points: e.map((q) => ({ x: q[0], y: q[1] })), line: true, color: COLORS[2] }));
    chart(grid, "Located coil positions (plan view)", "east (m)", "north (m)", pos, t.ellipses && t.ellipses.length ? "Each fix with its horizontal 95 % ellipse." : "",
      { plugins: { legend: { labels: { filter: (item) => item.text !== "" } } } });
    if (t.series.length) {
      const tab = el("table", {}, el("tr", {}, el("th", { class: "name" }, "series"), el("th", {}, "epochs"),
        el("th", {}, "median (m)"), el("th", {}, "max (m)"), el("th", {}, "median at 25–40 m")));
      for (const s of t.series) {
        const v = [...s.value_m].sort((a, b) => a - b);
        const far = s.value_m.filter((_, i) => s.range_m[i] >= 25 && s.range_m[i] <= 40).sort((a, b) => a - b);
        const med = (x) => (x.length ? x[Math.floor(x.length / 2)] : NaN);
        tab.append(el("tr", {}, el("td", { class: "name" }, s.name), el("td", {}, v.length), el("td", {}, fmt(med(v), 3)),
          el("td", {}, fmt(v[v.length - 1], 3)), el("td", {}, fmt(med(far), 3))));
      }
      root.append(tab);
    }
  }

  // What a driller reads first: the path's offset right of and above the straight line from the
  // first station to the last, against md, with its 95 % band; survey alone and fused.
  function drillerView(p, fused) {
    const grid = el("div", { class: "grid wide" });
    root.append(grid);
    const against = p.against || "the line entry–exit";
    for (const [key, band, title, y] of [["right", "right95", "Left / right of " + against, "right of it (m)"],
                                         ["up", "up95", "Up / down from " + against, "above it (m)"]]) {
      const sets = [];
      const add = (list, label, color) => {
        sets.push({ label: label, points: list.map((s) => ({ x: s.md, y: s[key] })), line: true, color: color });
        sets.push({ label: label + ", 95 % band", points: list.map((s) => ({ x: s.md, y: s[key] + s[band] })), line: true, color: color, dash: [4, 3] });
        sets.push({ label: "", points: list.map((s) => ({ x: s.md, y: s[key] - s[band] })), line: true, color: color, dash: [4, 3] });
      };
      add(p.stations, fused ? "survey alone" : "surveyed", COLORS[2]);
      const options = { plugins: { legend: { labels: { filter: (item) => item.text !== "" } } } };
      let caption = "The 95 % band is ±1.96σ of the position along that direction at each station.";
      if (fused) {
        add(p.fused_stations, "fused with the coil fixes", COLORS[0]);
        // Scaled to the fused path and its band (what the driller steers by); the survey alone,
        // metres off, runs off the chart where it is wider.
        const lo = Math.min(...p.fused_stations.map((s) => s[key] - s[band])), hi = Math.max(...p.fused_stations.map((s) => s[key] + s[band]));
        const pad = Math.max(0.1, 0.5 * (hi - lo));
        options.scales = { y: { min: lo - pad, max: hi + pad } };
        caption += " Scaled to the fused path: the survey alone's band runs off the chart where it is wider.";
      }
      chart(grid, title, "measured depth (m)", y, sets, caption, options);
    }
  }

  function borePath(p) {
    root.append(el("h2", {}, "Bore path: " + p.title));
    const fused = p.fused_stations !== undefined;
    drillerView(p, fused);
    const grid = el("div", { class: "grid" });
    root.append(grid);
    const drilled = fused ? "survey only (minimum curvature)" : "drilled (minimum curvature)";
    const plan = [{ label: drilled, points: p.stations.map((s) => ({ x: s.e, y: s.n })), line: true, color: COLORS[2] }];
    const section = [{ label: drilled, points: p.stations.map((s) => ({ x: s.s, y: s.v })), line: true, color: COLORS[2] }];
    if (p.plan.length) {
      plan.push({ label: "plan", points: p.plan.map((s) => ({ x: s.e, y: s.n })), line: true, color: "#222", dash: [5, 4] });
      section.push({ label: "plan", points: p.plan.map((s) => ({ x: s.s, y: s.v })), line: true, color: "#222", dash: [5, 4] });
    }
    const ring = (list, out, label, color) => list.forEach((e, i) => out.push({ label: i === 0 ? label : "", points: e.points.map((q) => ({ x: q[0], y: q[1] })), line: true, color: color }));
    ring(p.plan_ellipses, plan, fused ? "95 % ellipse, survey only" : "95 % ellipse", COLORS[3]);
    ring(p.section_ellipses, section, fused ? "95 % ellipse, survey only" : "95 % ellipse", COLORS[3]);
    if (fused) {
      plan.push({ label: "fused with the coil fixes", points: p.fused_stations.map((s) => ({ x: s.e, y: s.n })), line: true, color: COLORS[0] });
      section.push({ label: "fused with the coil fixes", points: p.fused_stations.map((s) => ({ x: s.s, y: s.v })), line: true, color: COLORS[0] });
      ring(p.fused_plan_ellipses, plan, "95 % ellipse, fused", COLORS[0]);
      ring(p.fused_section_ellipses, section, "95 % ellipse, fused", COLORS[0]);
      for (const [used, label, color] of [[true, "coil fixes used", COLORS[1]], [false, "coil fixes left out", "#c00"]]) {
        const c = p.coils.filter((f) => f.used === used);
        if (!c.length) continue;
        plan.push({ label: label, points: c.map((f) => ({ x: f.e, y: f.n })), color: color, radius: 4 });
        section.push({ label: label, points: c.map((f) => ({ x: f.s, y: f.v })), color: color, radius: 4 });
      }
    }
    const legend = { plugins: { legend: { labels: { filter: (item) => item.text !== "" } } } };
    chart(grid, "Plan view", "east (m)", "north (m)", plan, "Horizontal 95 % ellipses (χ²₂ = 5.99) at evenly spaced stations and the last.", legend);
    chart(grid, `Vertical section (azimuth ${fmt(p.section_azimuth_deg, 1)}°)`, "along the section (m)", "true vertical depth (m, down)", section,
      "95 % ellipses of the position in the section's plane.", merge(legend, { scales: { y: { reverse: true } } }));
  }

  // Two bores meeting: both ends in plan and section, where the fixes put B's coil from A, and
  // B's end as the fused B − A puts it with its 95 % ellipse.
  function meeting(m) {
    root.append(el("h2", {}, "The meeting"));
    if (m.words) root.append(el("p", { class: "note" }, m.words + "."));
    if (m.numbers && m.numbers.length)
      root.append(el("table", {}, ...m.numbers.map((r) => el("tr", {}, el("th", {}, r[0]), el("td", {}, r[1])))));
    if (m.fixes && m.fixes.length) {
      const head = ["md on A (m)", "md on B (m)", "verdict", "normalised residual", "offset (m)"];
      root.append(el("table", {}, el("tr", {}, ...head.map((h) => el("th", {}, h))),
        ...m.fixes.map((f) => el("tr", {}, el("td", {}, fmt(f.md_a_m, 2)), el("td", {}, fmt(f.md_b_m, 2)),
          el("td", {}, f.used ? "used" : "left out"), el("td", {}, fmt(f.normalised, 2)), el("td", {}, fmt(f.offset_m, 3))))));
    }
    const grid = el("div", { class: "grid" });
    root.append(grid);
    for (const [title, x, y, xt, yt, ring, extra] of [
      ["Plan view at the meeting", "e", "n", "east (m)", "north (m)", m.plan_ellipse, {}],
      [`Section at the meeting (azimuth ${fmt(m.section_azimuth_deg, 1)}°)`, "s", "v", "along A's last azimuth (m)", "true vertical depth (m, down)", m.section_ellipse, { scales: { y: { reverse: true } } }]]) {
      const sets = [
        { label: "bore A (fused)", points: m.a.map((p) => ({ x: p[x], y: p[y] })), line: true, color: COLORS[0], markers: true, radius: 2 },
        { label: "bore B (fused)", points: m.b.map((p) => ({ x: p[x], y: p[y] })), line: true, color: COLORS[1], markers: true, radius: 2 },
        { label: "B's coil by the fixes used", points: m.coils.filter((c) => c.used).map((c) => ({ x: c[x], y: c[y] })), color: COLORS[2], radius: 3 },
        { label: "B's end from A, 95 % ellipse", points: ring.map((q) => ({ x: q[0], y: q[1] })), line: true, color: COLORS[3] },
        { label: "B's end from A", points: [{ x: m.b_end[x], y: m.b_end[y] }], color: COLORS[3], radius: 4, style: "crossRot" },
      ];
      const out = m.coils.filter((c) => !c.used);
      if (out.length) sets.push({ label: "fixes left out", points: out.map((c) => ({ x: c[x], y: c[y] })), color: "#c00", radius: 4 });
      chart(grid, title, xt, yt, sets, "Each bore's last 60 m; the ellipse of B − A placed at A's end.", extra);
    }
  }

  function surveyRun(r) {
    root.append(el("h2", {}, "Survey run: " + r.title + " (interference " + r.mode + ")"));
    const grid = el("div", { class: "grid" });
    root.append(grid);
    const series = (list, key) => list.filter((p) => p[key] !== null).map((p) => ({ x: p.x, y: p[key] }));
    chart(grid, "Total field against the reference", r.x_label, "|B| − reference (nT)",
      [{ label: "uncorrected", points: series(r.before, "db"), color: COLORS[3], radius: 2.5 },
       { label: "corrected", points: series(r.after, "db"), color: COLORS[2], radius: 2.5 }],
      "What the drill string adds to |B| at each station, and what the run's estimate leaves: the corrected ones sit at the local field's departure from the reference (the estimate's Btotal), within the reference's σ.");
    chart(grid, "Dip against the reference", r.x_label, "dip − reference (deg)",
      [{ label: "uncorrected", points: series(r.before, "ddip"), color: COLORS[3], radius: 2.5 },
       { label: "corrected", points: series(r.after, "ddip"), color: COLORS[2], radius: 2.5 }], "");
    chart(grid, "Azimuth correction along the bore", r.x_label, "corrected − uncorrected azimuth (deg)",
      [{ label: "the interference's correction", points: series(r.after, "daz"), color: COLORS[0], radius: 2.5 }],
      "What removing the run's interference estimate turned each station's magnetic azimuth by (the declination is added on top, one value for the site).");
    const tab = el("table", {}, el("tr", {}, el("th", { class: "name" }, "term"), el("th", {}, "value"), el("th", {}, "1σ"),
      el("th", {}, "prior 1σ"), el("th", {}, "unit"), el("th", { class: "name" }, "determined by the run")));
    for (const t of r.terms)
      tab.append(el("tr", {}, el("td", { class: "name" }, t.name), el("td", {}, fmt(t.value, 2)), el("td", {}, fmt(t.sigma, 3)),
        el("td", {}, t.prior > 0 ? fmt(t.prior, 1) : "–"), el("td", {}, t.unit), el("td", { class: "name" }, t.determined ? "yes" : "no: " + t.why)));
    root.append(tab);
    root.append(el("p", {}, r.rejected.length ? "Stations rejected: " + r.rejected.map((s) => `${s.station} (${fmt(s.residual_sigma, 1)}σ)`).join(", ")
      : "No station rejected."));
    for (const n of r.notes) root.append(el("p", { class: "caption" }, n));
  }

  // Anti-collision. The least SF of all and its level: the first thing on the page.
  const LEVEL_COLORS = { stop: "#c62828", caution: "#ef8f00", clear: "#2e7d32" };
  function separationBanner(s) {
    const l = s.least;
    const box = el("div", { class: "least level-" + l.level, id: "least-sf", "data-sf": String(l.sf), "data-level": l.level,
      "data-md": String(l.md), "data-offset": l.offset },
      el("div", { class: "least-value" }, "SF " + fmt(l.sf, 2) + " · " + l.level.toUpperCase()),
      el("div", {}, `least separation factor against ${l.offset} at md ${fmt(l.md, 2)} ${s.unit}: ${fmt(l.distance, 2)} m centre to centre, ` +
        `clearance ${fmt(l.clearance, 2)} m, the offset ${l.direction}`),
      el("div", { class: "caption" }, `Levels: stop below ${fmt(s.stop_below, 2)}, caution below ${fmt(s.caution_below, 2)}, clear above.`));
    root.append(box);
  }

  function separation(s) {
    root.append(el("h2", {}, "Separation of " + s.reference + " from every offset"));
    const tab = el("table", {}, el("tr", {}, el("th", { class: "name" }, "offset"), el("th", {}, "least SF"), el("th", { class: "name" }, "level"),
      el("th", {}, `md (${s.unit})`), el("th", {}, "distance (m)"), el("th", {}, "clearance (m)"), el("th", {}, "rows")));
    const leastOf = (o) => o.rows.reduce((a, r) => (a === null || r.sf < a.sf ? r : a), null);
    for (const o of s.offsets) {
      const r = leastOf(o);
      tab.append(el("tr", {}, el("td", { class: "name" }, o.name), el("td", {}, fmt(r.sf, 3)),
        el("td", { class: "name level-text-" + r.level }, r.level), el("td", {}, fmt(r.md, 2)), el("td", {}, fmt(r.distance, 2)),
        el("td", {}, fmt(r.clearance, 2)), el("td", {}, o.rows.length)));
    }
    root.append(tab);
    const grid = el("div", { class: "grid wide" });
    root.append(grid);
    // SF against md, the levels as bands (stop red, caution amber, clear green).
    const mds = s.offsets.flatMap((o) => o.rows.map((r) => r.md));
    const x0 = Math.min(...mds), x1 = Math.max(...mds);
    const sfMax = Math.max(...s.offsets.flatMap((o) => o.rows.map((r) => r.sf)));
    const top = Math.max(2 * s.caution_below, Math.min(sfMax * 1.05, 5 * s.caution_below));
    const band = (y, fill, label, target) => ({ label, points: [{ x: x0, y }, { x: x1, y }], line: true, color: "rgba(0,0,0,0)", fill, target });
    const sets = [band(s.stop_below, "rgba(198,40,40,0.18)", "stop", "origin"), band(s.caution_below, "rgba(239,143,0,0.18)", "caution", "-1"),
      band(top, "rgba(46,125,50,0.10)", "clear", "-1")];
    s.offsets.forEach((o, i) => sets.push({ label: o.name, points: o.rows.map((r) => ({ x: r.md, y: Math.min(r.sf, top) })), line: true,
      markers: true, radius: 1.5, color: COLORS[i % COLORS.length] }));
    const c = chart(grid, "Separation factor along the bore", `reference md (${s.unit})`, "separation factor (–)", sets,
      `SF = (D − R_r − R_o − S_m) / (k √(σ_S² + σ_pa²)) at each station and at each local minimum between; values above ${fmt(top, 1)} drawn at the top.`,
      { scales: { y: { min: 0, max: top } } });
    c.data.datasets.forEach((d, i) => { if (i < 3) { d.fill = sets[i].target; d.pointRadius = 0; } });
    // The travelling cylinder: each row's offset around the reference, high side up, clockwise looking down-hole.
    const tc = { stop: [], caution: [], clear: [] };
    for (const o of s.offsets) for (const r of o.rows) {
      const a = r.hs * Math.PI / 180;
      tc[r.level].push({ x: r.distance * Math.sin(a), y: r.distance * Math.cos(a) });
    }
    const rMax = Math.max(1, ...s.offsets.flatMap((o) => o.rows.map((r) => r.distance)));
    const ring = (rad) => Array.from({ length: 73 }, (_, k) => ({ x: rad * Math.sin(k * Math.PI / 36), y: rad * Math.cos(k * Math.PI / 36) }));
    const tcSets = Object.entries(tc).filter(([, p]) => p.length).map(([lv, p]) => ({ label: lv, points: p, color: LEVEL_COLORS[lv], radius: 2.5 }));
    tcSets.push({ label: `${fmt(rMax, 1)} m`, points: ring(rMax), line: true, color: "#9aa3ad", dash: [4, 3] });
    tcSets.push({ label: `${fmt(rMax / 2, 1)} m`, points: ring(rMax / 2), line: true, color: "#c5cbd2", dash: [2, 3] });
    chart(grid, "Travelling cylinder", "left ← of the reference (m) → right", "above the reference (m, high side up)", tcSets,
      "Centre-to-centre distance to the offset at each row, by its clock position around the reference's axis (the high side at the top, clockwise looking down-hole), coloured by level.",
      { scales: { x: { min: -1.05 * rMax, max: 1.05 * rMax }, y: { min: -1.05 * rMax, max: 1.05 * rMax } }, square: true });
    // Plan and section at the least SF with both 95 % ellipses.
    const cr = s.closest.reference, co = s.closest.offset;
    const views = [["Plan at the closest approach", "e", "n", "east (m)", "north (m)", "plan_ellipse", {}],
      [`Section at the closest approach (along the reference's azimuth ${fmt(s.section_azimuth_deg, 1)}°)`, "s", "v",
        "horizontal, along the reference (m)", "true vertical depth (m, down)", "section_ellipse", { y: true }]];
    const pair = el("div", { class: "grid" });
    root.append(pair);
    for (const [title, x, y, xt, yt, ell, flip] of views) {
      const cx = (cr[x] + co[x]) / 2, cy = (cr[y] + co[y]) / 2;
      // Half the view: both ellipses and both points inside, at least 2 m.
      const reach = [cr, co].flatMap((p) => [[p[x], p[y]], ...p[ell]]).map((q) => Math.max(Math.abs(q[0] - cx), Math.abs(q[1] - cy)));
      const span = Math.max(2, 1.25 * Math.max(...reach));
      const near = (p) => Math.abs(p[x] - cx) <= 3 * span && Math.abs(p[y] - cy) <= 3 * span;
      const vs = [{ label: s.reference, points: s.reference_points.filter(near).map((p) => ({ x: p[x], y: p[y] })), line: true, color: COLORS[0], markers: true, radius: 1.5 }];
      s.wells.forEach((w, i) => vs.push({ label: w.name, points: w.points.filter(near).map((p) => ({ x: p[x], y: p[y] })), line: true,
        color: COLORS[(i + 1) % COLORS.length], markers: true, radius: 1.5 }));
      vs.push({ label: "reference, 95 % ellipse", points: cr[ell].map((q) => ({ x: q[0], y: q[1] })), line: true, color: COLORS[0], dash: [3, 2] });
      vs.push({ label: s.least.offset + ", 95 % ellipse", points: co[ell].map((q) => ({ x: q[0], y: q[1] })), line: true, color: COLORS[3], dash: [3, 2] });
      vs.push({ label: "closest approach", points: [{ x: cr[x], y: cr[y] }, { x: co[x], y: co[y] }], line: true, color: "#000", markers: true, radius: 3 });
      const scales = { x: { min: cx - span, max: cx + span }, y: { min: cy - span, max: cy + span } };
      if (flip.y) scales.y.reverse = true;
      chart(pair, title, xt, yt, vs, `Both wells within ${fmt(span, 1)} m of the closest approach (md ${fmt(s.least.md, 2)} ${s.unit}), the same range on both axes.`, { scales, square: true });
    }
  }

  // Data points Chart.js placed inside the plot area.
  function drawn(c) {
    const a = c.chartArea;
    let n = 0;
    c.data.datasets.forEach((d, i) => {
      for (const e of c.getDatasetMeta(i).data)
        if (Number.isFinite(e.x) && Number.isFinite(e.y) && e.x >= a.left - 1 && e.x <= a.right + 1 && e.y >= a.top - 1 && e.y <= a.bottom + 1) n++;
    });
    return n;
  }

  // Pixels drawn on a canvas (non-transparent), to show that a chart really painted.
  function ink(canvas) {
    const ctx = canvas.getContext("2d");
    const img = ctx.getImageData(0, 0, canvas.width, canvas.height).data;
    let n = 0;
    for (let i = 3; i < img.length; i += 4) if (img[i] !== 0) n++;
    return n;
  }

  try {
    if (data.separation) separationBanner(data.separation);
    header();
    if (data.separation) separation(data.separation);
    // A job's page leads with its path: what the driller reads first.
    if (data.path && data.lead === "path") borePath(data.path);
    if (data.certificate) certificate(data.certificate);
    if (data.calibration) calibrationTable(data.calibration);
    if (data.certificate) history(data.certificate);
    if (data.turns) turns(data.turns);
    if (data.nonlinearity) nonlinearity(data.nonlinearity);
    if (data.thermal) thermal(data.thermal);
    if (data.residuals) residuals(data.residuals);
    if (data.tracking) tracking(data.tracking);
    if (data.path && data.lead !== "path") borePath(data.path);
    if (data.path_b) borePath(data.path_b);
    if (data.meeting) meeting(data.meeting);
    if (data.run) surveyRun(data.run);
    for (const c of charts) {
      c.chart.update("none");
      c.canvas.dataset.ink = String(ink(c.canvas));
      c.canvas.dataset.drawn = String(drawn(c.chart));
    }
    document.body.dataset.charts = String(charts.length);
    document.body.dataset.height = String(document.documentElement.scrollHeight);
    document.body.dataset.status = "rendered";
  } catch (e) {
    reportError(e && e.stack ? e.stack : e);
    document.body.dataset.status = "failed";
  }
  if (!document.body.dataset.errors) document.body.dataset.errors = "0";
})();
