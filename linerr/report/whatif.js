// linerr what-if page: the linear error budget recomputed in the browser by superposition.
//
// The page embeds, for every deterministic source s, its response history Y_s(t) at its signed
// tolerance (report units, float32, decimated) and its end value (float64); for every noise
// source n its output variance history V_n(t) and north-east covariance C_n(t) at tolerance.
// With a scale k per source (group slider x per-axis factor):
//   deterministic error  D_o(t)  = sum_s k_s Y_s,o(t)
//   variance            Var_o(t) = sum_s k_s^2 Y_s,o(t)^2 + sum_n k_n^2 V_n,o(t)
//   north-east cov       P_ne(t) = sum_s k_s^2 Y_s,N(t) Y_s,E(t) + sum_n k_n^2 C_n(t)
// exactly what linerr.propagate.Covariance does (constant terms are random constants with the
// tolerance as one sigma; noise variances scale with the square of their density).
// CEP: the same formula as linerr.propagate.cep: principal variances l1 >= l2 of the 2x2
// horizontal covariance, CEP = sqrt(l1) c(sqrt(l2 / l1)), c the embedded Chebyshev series
// (degree 100) evaluated by the same Clenshaw recurrence as numpy.polynomial.chebyshev.chebval.
// The headline numbers (CEP rate and velocity sigma at the end) are computed from the float64
// end values, so they equal Python's budget at the same scales to rounding; the histories and
// the margins use the float32 decimated histories (7 significant digits, at the embedded times).
"use strict";

(function () {
  const D = JSON.parse(document.getElementById("whatif-data").textContent);

  function f32(b64) {
    const bin = atob(b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return new Float32Array(bytes.buffer);
  }

  const T = D.t;                     // s, float64 (JSON)
  const NT = T.length;
  const NO = D.outputs.length;
  const OI = {};
  D.outputs.forEach((o, i) => { OI[o] = i; });
  const S = D.det.names.length;
  const N = D.noise.names.length;
  const Y = f32(D.det.Y);            // (S, NO, NT)
  const V = N ? f32(D.noise.V) : new Float32Array(0);   // (N, NO, NT)
  const C = N ? f32(D.noise.C) : new Float32Array(0);   // (N, NT)
  const scale = {};                  // source -> k
  const groupLog = {};               // group -> log10 of the group factor
  const axisLog = {};                // source -> log10 of the per-axis factor
  D.groups.forEach((g) => { groupLog[g.name] = 0; g.members.forEach((m) => { axisLog[m] = 0; }); });

  // ---------------------------------------------------------------- CEP, as linerr.propagate.cep
  function chebval(x, c) {
    // numpy.polynomial.chebyshev.chebval (Clenshaw), same operation order
    let c0, c1;
    if (c.length === 1) { c0 = c[0]; c1 = 0; }
    else if (c.length === 2) { c0 = c[0]; c1 = c[1]; }
    else {
      const x2 = 2 * x;
      c0 = c[c.length - 2];
      c1 = c[c.length - 1];
      for (let i = 3; i <= c.length; i++) {
        const tmp = c0;
        c0 = c[c.length - i] - c1;
        c1 = tmp + c1 * x2;
      }
    }
    return c0 + c1 * x;
  }

  function principal(pnn, pee, pne) {
    const mean = 0.5 * (pnn + pee);
    const rad = Math.sqrt(Math.max(0.25 * (pnn - pee) ** 2 + pne ** 2, 0));
    return [Math.max(mean + rad, 0), Math.max(mean - rad, 0)];
  }

  function cep(pnn, pee, pne) {
    const [a, b] = principal(pnn, pee, pne);
    const big = Math.max(a, b), small = Math.min(a, b);
    const u = big > 0 ? small / big : 1;
    return Math.sqrt(big) * chebval(2 * Math.sqrt(u) - 1, D.cheb);
  }

  // P(|x| <= r) of the zero-mean 2-D Gaussian, the midpoint rule of linerr.propagate.cep
  function probWithin(r, l1, l2) {
    const n = D.reading.n_theta;
    let acc = 0;
    for (let j = 0; j < n; j++) {
      const th = (j + 0.5) * (0.5 * Math.PI / n);
      const s = l1 * Math.cos(th) ** 2 + l2 * Math.sin(th) ** 2;
      acc += s > 0 ? Math.exp(-(r * r) / (2 * s)) : 0;
    }
    return 1 - acc / n;
  }

  function radius(pnn, pee, pne, p) {
    if (p === 0.5) return cep(pnn, pee, pne);
    const [l1, l2] = principal(pnn, pee, pne);
    let lo = 0, hi = D.reading.radial_kappa * Math.sqrt(Math.max(pnn + pee, 1e-300));
    for (let i = 0; i < 45; i++) {
      const mid = 0.5 * (lo + hi);
      if (probWithin(mid, l1, l2) < p) lo = mid; else hi = mid;
    }
    return hi;
  }

  // ------------------------------------------------------------------------ superposition
  function scales() {
    D.groups.forEach((g) => {
      g.members.forEach((m) => { scale[m] = Math.pow(10, groupLog[g.name] + axisLog[m]); });
    });
    return scale;
  }

  function combine() {
    const k = scales();
    const det = new Float64Array(NO * NT), vr = new Float64Array(NO * NT);
    const vn = new Float64Array(NO * NT), ne = new Float64Array(NT), nne = new Float64Array(NT);
    const iN = OI.north, iE = OI.east;
    for (let s = 0; s < S; s++) {
      const ks = k[D.det.names[s]], k2 = ks * ks, base = s * NO * NT;
      if (ks === 0) continue;
      for (let q = 0; q < NO * NT; q++) {
        const y = Y[base + q];
        det[q] += ks * y;
        vr[q] += k2 * y * y;
      }
      for (let t = 0; t < NT; t++) ne[t] += k2 * Y[base + iN * NT + t] * Y[base + iE * NT + t];
    }
    for (let n = 0; n < N; n++) {
      const kn = k[D.noise.names[n]], k2 = kn * kn, base = n * NO * NT;
      for (let q = 0; q < NO * NT; q++) { vr[q] += k2 * V[base + q]; vn[q] += k2 * V[base + q]; }
      for (let t = 0; t < NT; t++) { ne[t] += k2 * C[n * NT + t]; nne[t] += k2 * C[n * NT + t]; }
    }
    return { det, vr, vn, ne, nne, k };
  }

  function endValues(k) {
    // float64 end values: the headline numbers
    const vr = new Float64Array(NO);
    let ne = 0;
    for (let s = 0; s < S; s++) {
      const k2 = k[D.det.names[s]] ** 2, row = D.det.Yend[s];
      for (let o = 0; o < NO; o++) vr[o] += k2 * row[o] * row[o];
      ne += k2 * row[OI.north] * row[OI.east];
    }
    for (let n = 0; n < N; n++) {
      const k2 = k[D.noise.names[n]] ** 2, row = D.noise.Vend[n];
      for (let o = 0; o < NO; o++) vr[o] += k2 * row[o];
      ne += k2 * D.noise.Cend[n];
    }
    const c = cep(vr[OI.north], vr[OI.east], ne);
    return { cep: c, rate: c / (D.t_end / 3600), vr };
  }

  // ----------------------------------------------------------------------------- readings
  function bound(lim, t) {
    return lim.rate !== null ? Math.max(lim.rate * t, lim.floor) : lim.max;
  }

  function value(lim, r, t) {
    const o = lim.output, m = currentReading();
    const horiz = o === "horizontal_position" || o === "cep";
    const at = (i, q) => i * NT + q;
    const ks = D.reading.noise_sigma;
    if (m === "statistical" || o === "cep") {
      if (horiz) {
        const p = o === "cep" ? 0.5 : D.reading.position_probability;
        return radius(r.vr[at(OI.north, t)], r.vr[at(OI.east, t)], r.ne[t], p);
      }
      return D.reading.velocity_z * Math.sqrt(r.vr[at(OI[o], t)]);
    }
    if (!horiz) {
      const sn = Math.sqrt(r.vn[at(OI[o], t)]);
      if (m === "signed") return Math.abs(r.det[at(OI[o], t)]) + ks * sn;
      let acc = 0;
      for (let s = 0; s < S; s++) acc += Math.abs(r.k[D.det.names[s]] * Y[s * NO * NT + at(OI[o], t)]);
      return acc + ks * sn;
    }
    const pnn = r.vn[at(OI.north, t)], pee = r.vn[at(OI.east, t)], pne = r.nne[t];
    const dn = r.det[at(OI.north, t)], de = r.det[at(OI.east, t)];
    if (m === "signed") {
      const h = Math.hypot(dn, de);
      const un = h > 0 ? dn / h : 1, ue = h > 0 ? de / h : 0;
      return h + ks * Math.sqrt(Math.max(un * un * pnn + 2 * un * ue * pne + ue * ue * pee, 0));
    }
    // worst case: support function of the zonotope over ND directions, / cos(pi / ND)
    const ND = D.reading.directions;
    let best = 0;
    for (let d = 0; d < ND; d++) {
      const a = (Math.PI * d) / ND, un = Math.cos(a), ue = Math.sin(a);
      let acc = 0;
      for (let s = 0; s < S; s++) {
        const base = s * NO * NT, kk = r.k[D.det.names[s]];
        acc += Math.abs(kk * (un * Y[base + at(OI.north, t)] + ue * Y[base + at(OI.east, t)]));
      }
      acc += ks * Math.sqrt(Math.max(un * un * pnn + 2 * un * ue * pne + ue * ue * pee, 0));
      if (acc > best) best = acc;
    }
    return best / Math.cos(Math.PI / ND);
  }

  function margins(r) {
    return D.limits.map((lim) => {
      let worst = Infinity, when = 0, val = 0, lb = 0;
      for (let t = 0; t < NT; t++) {
        if (T[t] < lim.start || T[t] > lim.end) continue;
        const L = bound(lim, T[t]);
        if (!(L > 0)) continue;
        const v = value(lim, r, t), m = (L - v) / L;
        if (m < worst) { worst = m; when = T[t]; val = v; lb = L; }
      }
      return { lim, margin: worst, when, val, bound: lb };
    });
  }

  function currentReading() { return document.getElementById("reading").value; }

  function words(m) {
    const pct = Math.abs(100 * m);
    const txt = pct < 1 ? pct.toFixed(2) : pct < 10 ? pct.toFixed(1) : pct.toFixed(0);
    return m >= 0 ? `within by ${txt} %` : `exceeds by ${txt} %`;
  }

  // ----------------------------------------------------------------------------- drawing
  // A redraw is plotly's animate fast path on the changing traces only (new y arrays, no
  // relayout): plotly's full redraw (restyle / react) redraws and measures every axis's tick
  // labels and re-derives the whole figure, 60-250 ms for these four panels, of which the data
  // itself is a few ms. The y ranges are set here, not autoranged: a panel's range changes (a
  // relayout of that axis) only when its data leave it or fill less than a third of it, so a
  // slider drag redraws axes a few times per decade, not on every step. Rapid moves coalesce:
  // a new frame interrupts the one in progress ("immediate"), so the page draws the latest only.
  const PANELS = D.panels;           // [[output, title, unit], ...]
  // typed arrays throughout: plotly takes them as they are (no per-point number check)
  const tmin = Float64Array.from(T, (x) => x / 60);
  // the two-sided one-sigma band as one trace: the upper branch, a gap, the lower branch
  const tband = new Float64Array(2 * NT + 1);
  tband.set(tmin, 0); tband[NT] = NaN; tband.set(tmin, NT + 1);
  const ANIM = { mode: "immediate", transition: { duration: 0 }, frame: { duration: 0, redraw: false } };
  const CONFIG = { responsive: true, displayModeBar: false };
  const FILL = 1 / 3;                // a range shrinks when its data fill less than this

  function axisName(p) { return p === 0 ? "" : String(p + 1); }

  // the traces that change with the sliders (their indices in the figure) and the spec lines
  // (fixed), per panel
  const DYN = [];
  const PANEL_OF = [];

  function traces(r, lims) {
    const out = [];
    const first = DYN.length === 0;
    PANELS.forEach(([o], p) => {
      const ax = axisName(p);
      const xa = "x" + ax, ya = "y" + ax;
      let sig, det;
      if (o === "horizontal_position") {
        sig = new Float64Array(NT);
        det = new Float64Array(NT);
        for (let t = 0; t < NT; t++) {
          sig[t] = cep(r.vr[OI.north * NT + t], r.vr[OI.east * NT + t], r.ne[t]);
          det[t] = Math.hypot(r.det[OI.north * NT + t], r.det[OI.east * NT + t]);
        }
      } else {
        sig = new Float64Array(2 * NT + 1);
        det = r.det.slice(OI[o] * NT, (OI[o] + 1) * NT);
        sig[NT] = NaN;
        for (let t = 0; t < NT; t++) {
          const v = Math.sqrt(r.vr[OI[o] * NT + t]);
          sig[t] = v;
          sig[NT + 1 + t] = -v;
        }
      }
      const sname = o === "horizontal_position" ? "CEP" : "one sigma";
      const band = o === "horizontal_position" ? tmin : tband;
      const add = (trace, dynamic) => {
        if (first) { if (dynamic) DYN.push(out.length); PANEL_OF.push(p); }
        out.push(trace);
      };
      add({ x: band, y: sig, xaxis: xa, yaxis: ya, name: sname, line: { color: "#1f77b4" }, connectgaps: false }, true);
      add({ x: tmin, y: det, xaxis: xa, yaxis: ya, name: "deterministic (signed tolerances)", line: { color: "#e76f51", dash: "dash" } }, true);
      lims.filter((m) => m.lim.output === o || (o === "horizontal_position" && m.lim.output === "cep")).forEach((m) => {
        const b = Float64Array.from(T, (x) => (x >= m.lim.start && x <= m.lim.end ? bound(m.lim, x) : NaN));
        add({ x: tmin, y: b, xaxis: xa, yaxis: ya, name: "spec limit", line: { color: "#b42318", dash: "dot" } }, false);
      });
    });
    return out;
  }

  function niceUp(v) {
    // the smallest 1, 2, 2.5 or 5 x 10^n at or above v
    const e = Math.pow(10, Math.floor(Math.log10(v)));
    for (const f of [1, 2, 2.5, 5, 10]) if (f * e >= v * (1 - 1e-12)) return f * e;
    return 10 * e;
  }

  const ranges = [];                 // per panel: the y range drawn

  function wantedRanges(tr) {
    // per panel, the range its data need: [0, H] for the radial error, [-H, H] otherwise
    const top = PANELS.map(() => 0);
    tr.forEach((trace, i) => {
      const p = PANEL_OF[i];
      for (const v of trace.y) if (Number.isFinite(v)) top[p] = Math.max(top[p], Math.abs(v));
    });
    return PANELS.map(([o], p) => {
      const need = 1.05 * (top[p] > 0 ? top[p] : 1e-12);
      const cur = ranges[p];
      const h = cur ? cur[1] : 0;
      const keep = cur && need <= h && need >= FILL * h;
      if (keep) return cur;
      const H = niceUp(need);
      return o === "horizontal_position" ? [0, H] : [-H, H];
    });
  }

  function layout(yr) {
    const lay = { height: 640, margin: { t: 30, l: 60, r: 10, b: 40 }, grid: { rows: 2, columns: 2, pattern: "independent" }, showlegend: false, hovermode: false };
    // no plotly legend and no hover layer: the legend is plain HTML above the plot
    PANELS.forEach(([o, title, unit], p) => {
      const ax = axisName(p);
      // the time axis never changes; the y ranges are set by wantedRanges (no autorange)
      lay["xaxis" + ax] = { title: { text: "time [min]" }, range: [0, tmin[NT - 1]], autorange: false };
      lay["yaxis" + ax] = { title: { text: `${title} [${unit}]` }, range: yr[p].slice(), autorange: false };
    });
    return lay;
  }

  let drawn = null;                  // the promise of the first plot, then of the last redraw

  function draw(r, lims) {
    const tr = traces(r, lims);
    const yr = wantedRanges(tr);
    if (drawn === null) {
      yr.forEach((x, p) => { ranges[p] = x; });
      return Plotly.newPlot("plot", tr, layout(yr), CONFIG);
    }
    const moved = {};
    yr.forEach((x, p) => {
      if (x !== ranges[p]) { moved["yaxis" + axisName(p) + ".range"] = x.slice(); ranges[p] = x; }
    });
    // a changed range first (it holds even if this frame is interrupted by the next move)
    if (Object.keys(moved).length) Plotly.relayout("plot", moved);
    return Plotly.animate("plot", { data: DYN.map((i) => ({ y: tr[i].y })), traces: DYN }, ANIM);
  }

  function fmt(x) { return Number.isFinite(x) ? x.toPrecision(4) : "n/a"; }

  let asked = 0;                     // redraws asked for; the timing shown is the last one's

  function update() {
    const t0 = performance.now();
    const r = combine();
    const end = endValues(r.k);
    const lims = margins(r);
    const el = document.getElementById("cep-rate");
    el.textContent = fmt(end.rate);
    el.dataset.value = end.rate.toPrecision(17);
    document.getElementById("cep-end").textContent = fmt(end.cep);
    ["v_north", "v_east"].forEach((o) => {
      const e = document.getElementById("sigma-" + o);
      const v = Math.sqrt(end.vr[OI[o]]);
      e.textContent = fmt(v);
      e.dataset.value = v.toPrecision(17);
    });
    const rows = lims.map((m) => {
      const cls = m.margin >= 0 ? "pass" : "fail";
      return `<tr><td>${m.lim.output}</td><td class="${cls}">${words(m.margin)}</td><td>${fmt(m.val)} / ${fmt(m.bound)} ${m.lim.unit}</td><td>${(m.when / 60).toFixed(1)}</td></tr>`;
    });
    document.getElementById("margins").innerHTML = rows.join("");
    D.groups.forEach((g) => {
      const lab = document.getElementById("val-" + g.name);
      const f = Math.pow(10, groupLog[g.name]);
      lab.textContent = `x${f.toPrecision(3)}: ${(g.nominal[0] * r.k[g.members[0]]).toPrecision(3)} ${g.unit}`;
    });
    const t1 = performance.now();
    const id = ++asked;
    const msEl = document.getElementById("ms");
    // the numbers above are final now; the figure follows when plotly has drawn it
    const p = Promise.resolve(draw(r, lims)).then(() => {
      if (id !== asked) return;      // a later move superseded this one
      const t2 = performance.now();
      msEl.textContent = (t2 - t0).toFixed(1);
      msEl.dataset.value = String(t2 - t0);
      msEl.dataset.compute = String(t1 - t0);
      msEl.dataset.draw = String(t2 - t1);
      msEl.dataset.drawn = String(id);
    }, () => {});                    // an interrupted frame: the next one reports
    drawn = p;
  }

  // Resolves when the figure shows the last move (every redraw asked for so far is drawn).
  function whenDrawn() {
    const id = asked;
    return new Promise((resolve) => {
      const check = () => {
        if (Number(document.getElementById("ms").dataset.drawn || 0) >= id) resolve(id);
        else setTimeout(check, 1);
      };
      check();
    });
  }

  // ------------------------------------------------------------------------------ controls
  function build() {
    const box = document.getElementById("sliders");
    D.groups.forEach((g) => {
      const div = document.createElement("div");
      div.className = "group";
      div.innerHTML = `<label>${g.name} <span class="val" id="val-${g.name}"></span></label>` +
        `<input type="range" min="-2" max="1" step="0.01" value="0" id="g-${g.name}" data-group="${g.name}">` +
        `<details><summary>per axis</summary>` +
        g.members.map((m, i) => `<div class="axis">${m} (${g.nominal[i].toPrecision(3)} ${g.unit}) ` +
          `<input type="range" min="-1" max="1" step="0.01" value="0" id="a-${m}" data-source="${m}"></div>`).join("") +
        `</details>`;
      box.appendChild(div);
    });
    box.addEventListener("input", (ev) => {
      const el = ev.target;
      if (el.dataset.group) groupLog[el.dataset.group] = parseFloat(el.value);
      if (el.dataset.source) axisLog[el.dataset.source] = parseFloat(el.value);
      update();
    });
    document.getElementById("reading").addEventListener("change", update);
    function load(ratios) {
      D.groups.forEach((g) => {
        const v = ratios && g.name in ratios ? Math.log10(ratios[g.name]) : 0;
        groupLog[g.name] = v;
        document.getElementById("g-" + g.name).value = String(v);
        g.members.forEach((m) => { axisLog[m] = 0; document.getElementById("a-" + m).value = "0"; });
      });
      update();
    }
    document.getElementById("nominal").addEventListener("click", () => load(null));
    const alloc = document.getElementById("allocated");
    if (D.allocated) alloc.addEventListener("click", () => load(D.allocated));
    else alloc.disabled = true;
    window.linerrWhatIf = { update, groupLog, axisLog, scales, whenDrawn, ranges };
    update();
  }

  build();
})();
