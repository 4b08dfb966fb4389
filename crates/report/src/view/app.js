// sweep view: the page's script. It reads the JSON document that `sweep view` embedded
// (crates/report/src/view/data.rs), draws every view with Apache ECharts (Canvas 2D) and
// links them through one selection: the AND over the brushed axes of the parallel
// coordinates. It fetches nothing. `window.chutesweepView` lets a script (the browser test)
// drive and read the page as a user would.
'use strict';
(function () {
  const DATA = JSON.parse(document.getElementById('chutesweep-data').textContent);
  const $ = (id) => document.getElementById(id);
  const N = DATA.run_id.length;
  const TABLE_ROWS = 500;
  const GREY = '#c5cad3';
  const RAMP = ['#440154', '#3b528b', '#21918c', '#5ec962', '#fde725'];
  const PALETTE = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b',
    '#e377c2', '#7f7f7f', '#bcbd22', '#17becf'];
  const charts = [];
  // Changes to the parallel coordinates, and the last one ECharts has finished drawing.
  let changes = 1, drawn = 0;

  function fail(message) {
    const box = $('page-error');
    box.hidden = false;
    box.textContent = 'This page could not draw everything: ' + message;
  }
  window.addEventListener('error', (e) => fail(e.message));

  // ---- numbers ---------------------------------------------------------------------------

  function bytesOf(b64) {
    const s = atob(b64);
    const u = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) u[i] = s.charCodeAt(i);
    return u;
  }
  // Little-endian doubles, exactly as runs.parquet holds them (NaN = null).
  function doubles(b64) {
    const u = bytesOf(b64);
    const view = new DataView(u.buffer);
    const out = new Float64Array(u.length / 8);
    for (let i = 0; i < out.length; i++) out[i] = view.getFloat64(8 * i, true);
    return out;
  }
  // 12-bit codes, two in three bytes (encode.rs); 4095 is NaN.
  function codes12(b64, n) {
    const u = bytesOf(b64);
    const out = new Uint16Array(n);
    for (let k = 0, b = 0; k < n; k += 2, b += 3) {
      out[k] = (u[b] << 4) | (u[b + 1] >> 4);
      if (k + 1 < n) out[k + 1] = ((u[b + 1] & 15) << 8) | u[b + 2];
    }
    return out;
  }
  function fmt(v) {
    if (v === null || v === undefined || Number.isNaN(v)) return '';
    if (Number.isInteger(v) && Math.abs(v) < 1e15) return String(v);
    const a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e7)) return v.toExponential(4).replace(/\.?0+e/, 'e');
    return String(Number(v.toPrecision(6)));
  }
  // Python's float literal of a double: JavaScript's shortest round-trip form parses back
  // to the same double in Python, so a bound printed here compares as the page compared.
  function py(v) { return Object.is(v, -0) ? '0' : String(v); }
  // The number with the fewest significant digits in [lo, hi], ends open or closed.
  function shortestIn(lo, hi, loOpen, hiOpen, preferHigh) {
    const ok = (x) => (loOpen ? x > lo : x >= lo) && (hiOpen ? x < hi : x <= hi);
    if (ok(0)) return 0;
    const ref = Math.max(Math.abs(Number.isFinite(lo) ? lo : 0), Math.abs(Number.isFinite(hi) ? hi : 0));
    const top = Math.ceil(Math.log10(ref || 1)) + 1;
    for (let k = top; k > top - 18; k--) {
      const step = Math.pow(10, k);
      const digits = Math.max(0, Math.min(100, -k));
      const candidates = [];
      if (Number.isFinite(lo)) candidates.push(Math.ceil(lo / step) * step);
      if (Number.isFinite(hi)) candidates[preferHigh ? 'unshift' : 'push'](Math.floor(hi / step) * step);
      for (const c of candidates) {
        const x = Number(c.toFixed(digits));
        if (ok(x)) return x;
      }
    }
    return null;
  }
  function niceTicks(lo, hi, count) {
    if (!(hi > lo)) return [lo];
    const raw = (hi - lo) / count;
    const mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= raw);
    const out = [];
    for (let t = Math.ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) {
      out.push(Number(t.toPrecision(12)));
    }
    return out;
  }
  function stem(path) {
    const base = path.split('/').pop();
    const dot = base.lastIndexOf('.');
    return dot > 0 ? base.slice(0, dot) : base;
  }

  // ---- columns and axes ------------------------------------------------------------------

  const columns = DATA.columns.map((c) => {
    const col = Object.assign({}, c);
    if (c.kind === 'number') {
      col.v = doubles(c.values);
      const hasRange = c.min !== undefined;
      const lo = hasRange ? c.min : 0;
      const hi = hasRange ? c.max : 1;
      let span = hi - lo;
      if (!(span > 0)) span = lo !== 0 ? Math.abs(lo) * 0.2 : 1;
      col.hasMissing = c.missing > 0;
      col.sentinel = lo - 0.14 * span;
      col.axisMin = col.hasMissing ? col.sentinel - 0.05 * span : lo - 0.05 * span;
      col.axisMax = hi + 0.05 * span;
      col.ticks = hasRange ? niceTicks(lo, hi, 5) : [];
      col.pos = new Float64Array(N);
      for (let i = 0; i < N; i++) col.pos[i] = Number.isFinite(col.v[i]) ? col.v[i] : col.sentinel;
      // Distinct shown values, sorted: the gaps a brushed range can be snapped within.
      col.sorted = Float64Array.from(new Set(col.v.filter(Number.isFinite))).sort();
    } else {
      col.v = Int32Array.from(c.codes);
      col.hasMissing = c.missing > 0;
      col.offset = col.hasMissing ? 1 : 0;
      const short = c.role === 'parameter' ? c.categories.map(stem) : c.categories.slice();
      col.labels = (col.hasMissing ? ['missing'] : []).concat(short);
      col.pos = new Float64Array(N);
      for (let i = 0; i < N; i++) col.pos[i] = col.v[i] < 0 ? 0 : col.v[i] + col.offset;
    }
    col.text = (i) => {
      if (col.kind === 'number') return fmt(col.v[i]);
      return col.v[i] < 0 ? '' : col.categories[col.v[i]];
    };
    col.value = (i) => (col.kind === 'number' ? col.v[i] : col.v[i]);
    col.isMissing = (i) => (col.kind === 'number' ? !Number.isFinite(col.v[i]) : col.v[i] < 0);
    return col;
  });
  const byName = new Map(columns.map((c) => [c.name, c]));
  const status = columns.find((c) => c.role === 'status');
  const reason = columns.find((c) => c.role === 'reason');
  const params = columns.filter((c) => c.role === 'parameter');
  const metrics = columns.filter((c) => c.role === 'metric');
  const motion = columns.find((c) => c.role === 'motion');
  const axes = params.concat(metrics, motion ? [motion] : [], DATA.counts.failed > 0 ? [status] : []);
  // Short axis names: a parameter's last path segment, or more of it where two would clash.
  function shortNames(list) {
    const names = list.map((c) => c.name.split('.'));
    return names.map((parts, k) => {
      for (let take = 1; take <= parts.length; take++) {
        const mine = parts.slice(-take).join('.');
        if (names.every((o, j) => j === k || o.slice(-take).join('.') !== mine)) return mine;
      }
      return list[k].name;
    });
  }
  // A long name wraps after a _ or a . (ECharts breaks lines at spaces only).
  function wrap(name, width) {
    const parts = name.split(/(?<=[_.])/);
    const lines = [''];
    for (const p of parts) {
      if (lines[lines.length - 1].length + p.length > width && lines[lines.length - 1]) lines.push('');
      lines[lines.length - 1] += p;
    }
    return lines.join('\n');
  }
  shortNames(axes).forEach((s, k) => { axes[k].short = wrap(s, 14); });

  const held = new Map();
  for (const r of DATA.trajectories.runs) held.set(r.run_id, r);
  const rowOf = new Map();
  for (let i = 0; i < N; i++) rowOf.set(DATA.run_id[i], i);

  // ---- header ----------------------------------------------------------------------------

  function header() {
    const s = DATA.study, n = DATA.counts;
    $('title').textContent = s.name + ': sweep view';
    $('description').textContent = s.description;
    const facts = [
      s.sampler + ' sampler', n.runs.toLocaleString('en') + ' runs (' + n.ok.toLocaleString('en') +
        ' ok, ' + n.failed.toLocaleString('en') + ' failed)', 'seed ' + s.seed,
      'chutesweep ' + s.version, 'folder ' + s.folder + '/', 'table ' + s.runs_file];
    $('facts').textContent = facts.join(' · ');
    if (n.shown < n.runs) {
      const note = $('sample-note');
      note.hidden = false;
      note.textContent = 'This study has ' + n.runs.toLocaleString('en') + ' runs, more than the ' +
        n.max_shown.toLocaleString('en') + ' a page shows: every view here holds a seeded sample of ' +
        n.shown.toLocaleString('en') + ' runs (the first in an order fixed by the study seed ' + s.seed +
        ', so the page is the same every time it is made). Counts are of the sample; the polars ' +
        'filter applies the brushed ranges to the whole table.';
    }
  }

  // ---- selection -------------------------------------------------------------------------

  let parallel = null;
  let intervals = axes.map(() => []);
  let selected = Uint8Array.from({ length: N }, () => 1);
  let selectedRows = [];
  let brushed = false;
  let snapping = false;

  function currentIntervals() {
    const model = parallel.getModel();
    return axes.map((c, j) => {
      const m = model.getComponent('parallelAxis', j);
      return m ? m.activeIntervals.map((iv) => [iv[0], iv[1]]) : [];
    });
  }
  // A brushed range moved to the shortest numbers inside the gaps around the values it
  // holds: the same runs, a range a person can read (`is_between(6.9, 7.1)`).
  function snap(c, iv) {
    if (c.kind !== 'number') return iv;
    const [a, b] = iv;
    const s = c.sorted;
    let first = -1, last = -1;
    for (let k = 0; k < s.length; k++) {
      if (s[k] >= a && s[k] <= b) { if (first < 0) first = k; last = k; }
    }
    if (first < 0) return iv;
    const coversMissing = c.hasMissing && a <= c.sentinel && c.sentinel <= b;
    const prev = first > 0 ? s[first - 1] : (c.hasMissing ? c.sentinel : -Infinity);
    const next = last + 1 < s.length ? s[last + 1] : c.axisMax;
    // Of two bounds as short, the one nearer the values held (0.5 rather than 0.3 for a
    // range that starts at the grid's 0.5).
    let lo = coversMissing ? a : shortestIn(prev, s[first], true, false, true);
    let hi = shortestIn(s[last], next, false, last + 1 < s.length, false);
    if (lo === null) lo = s[first];
    if (hi === null) hi = s[last];
    return [lo, hi];
  }
  function same(x, y) {
    return x.length === y.length && x.every((iv, k) => iv[0] === y[k][0] && iv[1] === y[k][1]);
  }
  function onBrush() {
    const now = currentIntervals();
    if (!snapping) {
      const snapped = now.map((ivs, j) => ivs.map((iv) => snap(axes[j], iv)));
      const moved = [];
      snapped.forEach((ivs, j) => { if (!same(ivs, now[j])) moved.push(j); });
      if (moved.length) {
        snapping = true;
        setTimeout(() => {
          try {
            for (const j of moved) {
              parallel.dispatchAction({ type: 'axisAreaSelect', parallelAxisIndex: j, intervals: snapped[j] }, { silent: true });
            }
            redrawCovers();
          } finally {
            snapping = false;
          }
          onBrush();
        }, 0);
        return;
      }
    }
    intervals = now;
    changes++;
    recompute();
  }
  // ECharts redraws a brushed range as the pointer left it; after the range is snapped (or
  // cleared) by the page, a resize (to the same size) redraws every range as it now is.
  function redrawCovers() {
    parallel.resize({ silent: true });
  }
  function recompute() {
    brushed = intervals.some((ivs) => ivs.length > 0);
    selected.fill(1);
    intervals.forEach((ivs, j) => {
      if (!ivs.length) return;
      const p = axes[j].pos;
      for (let i = 0; i < N; i++) {
        if (!selected[i]) continue;
        let inside = false;
        for (const iv of ivs) { if (iv[0] <= p[i] && p[i] <= iv[1]) { inside = true; break; } }
        if (!inside) selected[i] = 0;
      }
    });
    selectedRows = [];
    for (let i = 0; i < N; i++) if (selected[i]) selectedRows.push(i);
    const count = selectedRows.length.toLocaleString('en') + ' of ' + N.toLocaleString('en') +
      ' runs selected' + (brushed ? '' : ' (no axis is brushed)');
    $('selection-count').textContent = count;
    drawScatter();
    drawTable();
    drawFilter();
    drawCampaign();
  }

  // ---- the polars filter -----------------------------------------------------------------

  function clauseOf(c, ivs) {
    const col = 'pl.col(' + JSON.stringify(c.name) + ')';
    const terms = [];
    if (c.kind === 'number') {
      let missing = false;
      const ranges = [];
      for (const [a, b] of ivs) {
        if (c.hasMissing && a <= c.sentinel && c.sentinel <= b) missing = true;
        // Only the part of the range that can hold a value of the whole table matters.
        if (c.min === undefined || b < c.min || a > c.max) continue;
        ranges.push([a, b]);
      }
      for (const [a, b] of ranges) {
        const below = a <= c.min, above = b >= c.max;
        if (below && above) terms.push(col + '.is_not_null()');
        else if (below) terms.push('(' + col + ' <= ' + py(b) + ')');
        else if (above) terms.push('(' + col + ' >= ' + py(a) + ')');
        else terms.push(col + '.is_between(' + py(a) + ', ' + py(b) + ')');
      }
      if (missing) terms.push(c.nonfinite ? col + '.is_null() | ~' + col + '.is_finite()' : col + '.is_null()');
    } else {
      const picked = new Set();
      for (const [a, b] of ivs) {
        for (let k = 0; k < c.labels.length; k++) if (a <= k && k <= b) picked.add(k);
      }
      if (picked.size === c.labels.length) return null;
      const names = [];
      for (const k of [...picked].sort((x, y) => x - y)) {
        if (c.hasMissing && k === 0) continue;
        names.push(c.categories[k - c.offset]);
      }
      if (names.length === 1) terms.push('(' + col + ' == ' + JSON.stringify(names[0]) + ')');
      else if (names.length > 1) terms.push(col + '.is_in([' + names.map((s) => JSON.stringify(s)).join(', ') + '])');
      if (c.hasMissing && picked.has(0)) terms.push(col + '.is_null()');
    }
    if (!terms.length) return 'pl.lit(False)';
    if (terms.length === 1) return terms[0].replace(/^\((.*)\)$/, '$1');
    return terms.join(' | ');
  }
  function filterText() {
    const file = DATA.study.runs_file;
    const lines = ['import polars as pl', '',
      'runs = pl.read_parquet(' + JSON.stringify(file) + ')  # in the folder ' + DATA.study.folder + '/'];
    const clauses = [];
    intervals.forEach((ivs, j) => {
      if (!ivs.length) return;
      const clause = clauseOf(axes[j], ivs);
      if (clause !== null) clauses.push(clause);
    });
    if (!brushed || !clauses.length) {
      lines.push('selected = runs  # no axis is brushed: every run');
    } else {
      lines.push('selected = runs.filter(');
      for (const c of clauses) lines.push('    ' + c + ',');
      lines.push(')');
    }
    return lines.join('\n');
  }
  function drawFilter() { $('polars-filter').textContent = filterText(); }
  function copyFilter() {
    const text = filterText();
    const said = (m) => { $('copy-status').textContent = m; };
    const fallback = () => {
      const range = document.createRange();
      range.selectNodeContents($('polars-filter'));
      const sel = window.getSelection();
      sel.removeAllRanges();
      sel.addRange(range);
      let ok = false;
      try { ok = document.execCommand('copy'); } catch (e) { ok = false; }
      said(ok ? 'copied' : 'selected: press Ctrl+C (or Cmd+C) to copy');
    };
    if (navigator.clipboard && window.isSecureContext) {
      navigator.clipboard.writeText(text).then(() => said('copied'), fallback);
    } else {
      fallback();
    }
  }

  // ---- parallel coordinates --------------------------------------------------------------

  function visualFor(c, dimension, seriesIndex) {
    if (c.kind === 'number') {
      const lo = c.min === undefined ? 0 : c.min, hi = c.max === undefined ? 1 : c.max;
      const top = hi > lo ? hi : lo + 1;
      // A range strictly inside the extent: ECharts then greys what lies outside it (the
      // missing band's values) instead of clamping them to the ramp's ends.
      return {
        type: 'continuous', seriesIndex, dimension, min: lo - (top - lo) * 1e-9, max: top, range: [lo, top],
        calculable: false, right: 6, top: 'middle', itemHeight: 180, precision: 3,
        text: [fmt(hi), fmt(lo)], textStyle: { fontSize: 11 },
        inRange: { color: RAMP }, outOfRange: { color: GREY },
      };
    }
    return {
      type: 'piecewise', seriesIndex, dimension, right: 6, top: 'middle', textStyle: { fontSize: 11 },
      pieces: c.labels.map((label, k) => ({ value: k, label, color: c.hasMissing && k === 0 ? GREY : PALETTE[(k - c.offset) % PALETTE.length] })),
      outOfRange: { color: GREY },
    };
  }
  function axisOption(c, j) {
    const isParam = c.role === 'parameter';
    const base = {
      dim: j, name: c.short, realtime: false,
      nameTextStyle: { color: isParam ? '#1f5fbf' : '#1d2430', fontWeight: isParam ? 'bold' : 'normal', fontSize: 11, lineHeight: 13 },
      axisLabel: { fontSize: 10, color: '#4a5260' },
      areaSelectStyle: { width: 22, borderWidth: 1, borderColor: '#1f5fbf', color: '#7fa6e6', opacity: 0.4 },
    };
    if (c.kind === 'number') {
      const marks = c.ticks.concat(c.hasMissing ? [c.sentinel] : []);
      return Object.assign(base, {
        type: 'value', min: c.axisMin, max: c.axisMax,
        axisLabel: Object.assign(base.axisLabel, { customValues: marks, formatter: (v) => (c.hasMissing && v === c.sentinel ? 'missing' : fmt(v)) }),
        axisTick: { customValues: marks },
      });
    }
    return Object.assign(base, { type: 'category', data: c.labels });
  }
  const colourChoices = metrics.concat(params, motion ? [motion] : [], DATA.counts.failed > 0 ? [status] : []);
  let colour = colourChoices[0];
  function drawParallel() {
    parallel = echarts.init($('parallel'), null, { renderer: 'canvas' });
    charts.push(parallel);
    const rows = new Array(N);
    for (let i = 0; i < N; i++) {
      const row = new Array(axes.length);
      for (let j = 0; j < axes.length; j++) row[j] = axes[j].pos[i];
      rows[i] = row;
    }
    const many = N > 2000;
    parallel.setOption({
      animation: false,
      parallel: { left: 58, right: 110, top: 78, bottom: 28, parallelAxisDefault: { nameGap: 10 } },
      parallelAxis: axes.map(axisOption),
      visualMap: colour ? [visualFor(colour, axes.indexOf(colour), 0)] : [],
      tooltip: many ? undefined : { trigger: 'item', confine: true, formatter: (p) => tooltipOf(p.dataIndex) },
      series: [{
        type: 'parallel', data: rows, silent: many, smooth: false,
        progressive: 1000, progressiveThreshold: 4000,
        lineStyle: { width: 1, opacity: many ? 0.22 : 0.5 },
        inactiveOpacity: 0.035, activeOpacity: many ? 0.6 : 0.85,
        emphasis: { lineStyle: { width: 2.5, opacity: 1 } },
      }],
    });
    parallel.on('axisAreaSelected', onBrush);
    parallel.on('click', (p) => { if (p.seriesType === 'parallel') showRun(p.dataIndex, false); });
    track(parallel);
  }
  function tooltipOf(i) {
    const lines = ['run ' + DATA.run_id[i] + (status.v[i] >= 0 ? ' (' + status.categories[status.v[i]] + ')' : '')];
    for (const c of params.concat(metrics)) lines.push(escapeHtml(c.name) + ': ' + (c.isMissing(i) ? 'missing' : escapeHtml(c.text(i))));
    return lines.join('<br>');
  }
  function escapeHtml(s) {
    return String(s).replace(/[&<>"']/g, (ch) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[ch]));
  }
  function setColour(name) {
    colour = byName.get(name);
    const j = axes.indexOf(colour);
    changes++;
    parallel.setOption({ visualMap: [visualFor(colour, j, 0)] }, { replaceMerge: ['visualMap'] });
  }
  function track(chart) {
    // 'finished' comes in a later animation frame, once every line is drawn.
    chart.on('finished', () => { drawn = changes; });
  }

  // ---- scatter ---------------------------------------------------------------------------

  let scatter = null;
  const scatterChoices = params.concat(metrics);
  function scatterValue(c, i) {
    if (c.kind === 'number') return Number.isFinite(c.v[i]) ? c.v[i] : null;
    return c.pos[i];
  }
  function axisFor(c, name) {
    const base = { name, nameLocation: 'middle', nameGap: 28, nameTextStyle: { fontSize: 11 }, axisLabel: { fontSize: 10, formatter: (v) => fmt(v) } };
    if (c.kind === 'number') return Object.assign(base, { type: 'value', scale: true });
    return Object.assign(base, { type: 'category', data: c.labels, axisLabel: { fontSize: 10 } });
  }
  function drawScatter() {
    if (!scatter) return;
    const xc = byName.get($('scatter-x').value), yc = byName.get($('scatter-y').value);
    const cc = byName.get($('scatter-colour').value);
    if (!xc || !yc) return;
    const chosen = [], others = [];
    let dropped = 0;
    const below = cc.kind === 'number' ? (cc.min === undefined ? -1 : cc.min - 1e9 - Math.abs(cc.min)) : -1;
    for (let i = 0; i < N; i++) {
      const x = scatterValue(xc, i), y = scatterValue(yc, i);
      if (x === null || y === null) { if (selected[i]) dropped++; continue; }
      if (selected[i]) {
        const cv = cc.kind === 'number' ? (Number.isFinite(cc.v[i]) ? cc.v[i] : below) : cc.pos[i];
        chosen.push([x, y, cv, i]);
      } else {
        others.push([x, y, 0, i]);
      }
    }
    const large = N > 2000;
    scatter.setOption({
      animation: false,
      grid: { left: 64, right: 96, top: 20, bottom: 44 },
      tooltip: { trigger: 'item', confine: true, formatter: (p) => tooltipOf(p.data[3]) },
      xAxis: axisFor(xc, xc.name), yAxis: Object.assign(axisFor(yc, yc.name), { nameGap: 48 }),
      visualMap: [visualFor(cc, 2, 1)],
      series: [
        { name: 'other runs', type: 'scatter', data: others, symbolSize: 4, large, itemStyle: { color: GREY, opacity: 0.6 } },
        { name: 'selected runs', type: 'scatter', data: chosen, symbolSize: large ? 5 : 7, large, itemStyle: { opacity: 0.9 } },
      ],
    }, { notMerge: true });
    $('scatter-note').textContent = (dropped ? dropped + ' selected run(s) have no ' +
      (xc.kind === 'number' && yc.kind === 'number' ? xc.name + ' or ' + yc.name : 'value') + ' (missing) and are not drawn. ' : '') +
      'Grey: runs outside the selection; coloured by ' + cc.name + '.';
  }
  function setupScatter() {
    const fill = (select, list, pick) => {
      for (const c of list) {
        const o = document.createElement('option');
        o.value = c.name;
        o.textContent = c.name;
        select.appendChild(o);
      }
      if (pick) select.value = pick.name;
    };
    const firstMetric = metrics[0] || params[0];
    const numericParam = params.find((c) => c.kind === 'number') || params[0];
    fill($('scatter-x'), scatterChoices, numericParam || firstMetric);
    fill($('scatter-y'), metrics.length ? metrics : scatterChoices, firstMetric);
    fill($('scatter-colour'), colourChoices, metrics[1] || colour);
    if (!scatterChoices.length) return;
    scatter = echarts.init($('scatter'), null, { renderer: 'canvas' });
    charts.push(scatter);
    scatter.on('click', (p) => { if (p.data) showRun(p.data[3], false); });
    for (const id of ['scatter-x', 'scatter-y', 'scatter-colour']) $(id).addEventListener('change', drawScatter);
  }

  // ---- table -----------------------------------------------------------------------------

  const tableColumns = [{ name: 'run_id', kind: 'id' }].concat(
    params.map((c) => ({ name: c.name, kind: 'col', col: c, param: true })),
    metrics.map((c) => ({ name: c.name, kind: 'col', col: c })),
    motion ? [{ name: motion.name, kind: 'col', col: motion }] : [],
    [{ name: 'status', kind: 'col', col: status }, { name: 'reason', kind: 'col', col: reason, reason: true }]);
  let sortKey = 0, sortDir = 1;
  let current = -1;
  function compareRows(a, b) {
    const t = tableColumns[sortKey];
    if (t.kind === 'id') return sortDir * (DATA.run_id[a] - DATA.run_id[b]);
    const c = t.col;
    const ma = c.isMissing(a), mb = c.isMissing(b);
    if (ma || mb) return ma === mb ? DATA.run_id[a] - DATA.run_id[b] : (ma ? 1 : -1);
    let d;
    if (c.kind === 'number') d = c.v[a] - c.v[b];
    else d = c.text(a) < c.text(b) ? -1 : (c.text(a) > c.text(b) ? 1 : 0);
    return d !== 0 ? sortDir * d : DATA.run_id[a] - DATA.run_id[b];
  }
  function drawTableHead() {
    const tr = document.createElement('tr');
    tableColumns.forEach((t, k) => {
      const th = document.createElement('th');
      th.textContent = t.name + (k === sortKey ? (sortDir > 0 ? ' ▲' : ' ▼') : '');
      th.title = 'sort by ' + t.name;
      if (t.param) th.className = 'param';
      if (t.col && t.col.kind === 'text') th.className += ' text';
      th.addEventListener('click', () => {
        if (sortKey === k) sortDir = -sortDir; else { sortKey = k; sortDir = 1; }
        drawTable();
      });
      tr.appendChild(th);
    });
    const thead = document.querySelector('#runs thead');
    thead.replaceChildren(tr);
  }
  function drawTable() {
    drawTableHead();
    const rows = selectedRows.slice().sort(compareRows);
    const body = document.createDocumentFragment();
    for (const i of rows.slice(0, TABLE_ROWS)) {
      const tr = document.createElement('tr');
      tr.dataset.run = String(DATA.run_id[i]);
      if (i === current) tr.className = 'current';
      for (const t of tableColumns) {
        const td = document.createElement('td');
        if (t.kind === 'id') {
          td.textContent = DATA.run_id[i] + (held.has(DATA.run_id[i]) ? ' •' : '');
          td.title = held.has(DATA.run_id[i]) ? 'trajectory held: click to see it' : 'no trajectory held';
        } else {
          const c = t.col;
          if (c.isMissing(i)) { td.className = 'missing'; td.textContent = t.reason ? '' : 'missing'; }
          else if (c.kind === 'number') { td.textContent = fmt(c.v[i]); td.title = String(c.v[i]); }
          else {
            td.textContent = t.param ? stem(c.text(i)) : c.text(i);
            td.title = c.text(i);
            td.className = t.reason ? 'reason' : 'text';
          }
        }
        tr.appendChild(td);
      }
      tr.addEventListener('click', () => showRun(i, true));
      body.appendChild(tr);
    }
    document.querySelector('#runs tbody').replaceChildren(body);
    $('table-count').textContent = '(' + rows.length.toLocaleString('en') + ')';
    $('table-note').textContent = (rows.length > TABLE_ROWS ? 'The first ' + TABLE_ROWS + ' of ' +
      rows.length.toLocaleString('en') + ' selected runs in this order; brush to narrow, or copy the filter to get them all. ' : '') +
      'Click a heading to sort; • marks a run whose trajectory the page holds. ' + trajectoriesSaid();
  }
  function trajectoriesSaid() {
    const t = DATA.trajectories;
    const ok = DATA.counts.ok;
    if (!t.runs.length) return 'The page holds no trajectory: ' + (t.note || 'none were kept') + '.';
    const from = t.source === 'table' ? 'from the study\'s trajectories table' : 'run again through the study (it kept no trajectories; its files are unchanged since it ran)';
    return 'Trajectories held for ' + t.runs.length.toLocaleString('en') + ' of the ' +
      ok.toLocaleString('en') + ' runs that succeeded, ' + from + (t.note ? ': ' + t.note : '') + '.';
  }

  // ---- one run up close ------------------------------------------------------------------

  const runCharts = {};
  function decodeRun(r) {
    const codes = codes12(r.codes, 8 * r.n);
    const series = [];
    for (let s = 0; s < 8; s++) {
      const [lo, hi] = r.ranges[s];
      const out = new Float64Array(r.n);
      for (let k = 0; k < r.n; k++) {
        const q = codes[s * r.n + k];
        out[k] = q === 4095 ? NaN : lo + (q / 4094) * (hi - lo);
      }
      series.push(out);
    }
    return series;
  }
  function lineChart(id, title, xName, yName, lines, extra) {
    let chart = runCharts[id];
    if (!chart) { chart = runCharts[id] = echarts.init($(id), null, { renderer: 'canvas' }); charts.push(chart); }
    chart.setOption(Object.assign({
      animation: false,
      title: { text: title, left: 0, top: 0, textStyle: { fontSize: 12, fontWeight: 'normal' } },
      grid: { left: 58, right: 16, top: 34, bottom: 34 },
      tooltip: { trigger: 'axis', valueFormatter: (v) => fmt(v) },
      legend: lines.length > 1 ? { top: 0, right: 0, textStyle: { fontSize: 10 }, itemHeight: 6, itemWidth: 14 } : undefined,
      xAxis: { type: 'value', name: xName, nameLocation: 'middle', nameGap: 20, scale: true, nameTextStyle: { fontSize: 10 }, axisLabel: { fontSize: 10 } },
      yAxis: { type: 'value', name: yName, nameTextStyle: { fontSize: 10 }, scale: true, axisLabel: { fontSize: 10, formatter: (v) => fmt(v) } },
      dataZoom: [{ type: 'inside', xAxisIndex: 0 }],
      series: lines.map((l, k) => ({ name: l.name, type: 'line', data: l.data, showSymbol: false, lineStyle: { width: 1.2 }, color: PALETTE[k] })),
    }, extra || {}), { notMerge: true });
  }
  // The run's coning period (s), else its oscillation period; null when it has neither.
  function periodOf(i) {
    for (const name of ['coning_period_s', 'oscillation_period_s']) {
      const c = byName.get(name);
      if (c && c.kind === 'number' && Number.isFinite(c.v[i]) && c.v[i] > 0) return c.v[i];
    }
    return null;
  }
  function extent(xs) {
    let lo = Infinity, hi = -Infinity;
    for (const v of xs) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    return lo <= hi ? [lo, hi] : [0, 0];
  }
  // xs minus its centred running mean over `window` seconds of t; NaN within half a window
  // of either end, where the window would be cut short.
  function aboutRunningMean(t, xs, window) {
    const out = new Float64Array(xs.length);
    const n = xs.length;
    let a = 0, b = 0, sum = 0;
    for (let k = 0; k < n; k++) {
      while (b < n && t[b] <= t[k] + window / 2) sum += xs[b++];
      while (t[a] < t[k] - window / 2) sum -= xs[a++];
      const whole = t[k] - window / 2 >= t[0] && t[k] + window / 2 <= t[n - 1];
      out[k] = whole ? xs[k] - sum / (b - a) : NaN;
    }
    return out;
  }
  function showRun(i, scroll) {
    current = i;
    const id = DATA.run_id[i];
    document.querySelectorAll('#runs tbody tr').forEach((tr) => { tr.className = tr.dataset.run === String(id) ? 'current' : ''; });
    $('run-title').textContent = 'Run ' + id + ' up close';
    const values = $('run-values');
    const table = document.createElement('table');
    for (const c of params.concat(metrics, motion ? [motion] : [], [status, reason])) {
      if (c.role === 'reason' && c.isMissing(i)) continue;
      const tr = document.createElement('tr');
      const a = document.createElement('td'), b = document.createElement('td');
      a.textContent = c.name;
      b.textContent = c.isMissing(i) ? 'missing' : c.text(i);
      tr.append(a, b);
      table.appendChild(tr);
    }
    values.replaceChildren(table);
    const r = held.get(id);
    $('run-charts').hidden = false;
    if (!r) {
      // A failed run is one with a reason (the status names are the table's, not spelled here).
      $('run-note').textContent = !reason.isMissing(i)
        ? 'This run failed (' + reason.text(i) + '): it has no trajectory.'
        : 'The page does not hold this run\'s trajectory. ' + trajectoriesSaid();
      for (const k of Object.keys(runCharts)) runCharts[k].clear();
    } else {
      const [t, e1, e2, h, alpha, spin, x, y] = decodeRun(r);
      const pairs = (xs, ys) => Array.from(xs, (v, k) => [v, ys[k]]);
      const e = r.along_wind ? ['E1 along the wind', 'E2 across'] : ['east', 'north'];
      $('run-note').textContent = 'Its descent, sampled every second from the release, ' +
        (DATA.trajectories.source === 'table' ? 'from the study\'s trajectories table' : 'run again through the study (which kept no trajectories)') +
        (r.along_wind ? '' : '; the wind direction could not be had, so the error is shown east and north') + '. Scroll on a plot to zoom.';
      lineChart('run-error', (r.along_wind ? 'E1, E2' : 'error') + ' (ft/s)', 't_s', '', [{ name: e[0], data: pairs(t, e1) }, { name: e[1], data: pairs(t, e2) }]);
      lineChart('run-altitude', 'altitude h_ft (ft)', 't_s', '', [{ name: 'h_ft', data: pairs(t, h) }]);
      lineChart('run-alpha', 'angle of attack alpha_deg (deg)', 't_s', '', [{ name: 'alpha_deg', data: pairs(t, alpha) }]);
      lineChart('run-spin', 'spin rate spin_rate_rad_s (rad/s)', 't_s', '', [{ name: 'spin_rate_rad_s', data: pairs(t, spin) }]);
      // From above. The drift with the wind is thousands of feet, the coning circle tens:
      // the helix shows as the position about its running mean over one coning period
      // (which takes the circle out of the mean and leaves the drift), the track as it is.
      const period = periodOf(i);
      $('helix-controls').hidden = period === null;
      const helix = period !== null && $('helix-mode').value === 'helix';
      const hx = helix ? aboutRunningMean(t, x, period) : x, hy = helix ? aboutRunningMean(t, y, period) : y;
      const [x0, x1] = extent(hx), [y0, y1] = extent(hy);
      // East and north on one scale, so a circle looks round.
      const half = Math.max(x1 - x0, y1 - y0, 1) * 0.55;
      const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
      const what = helix ? 'the helix from above: about its mean over ' + fmt(period) + ' s (ft)' : 'ground track from above (ft)';
      lineChart('run-helix', what, '', '', [{ name: helix ? 'helix' : 'track', data: pairs(hx, hy) }], {
        xAxis: { type: 'value', name: 'x_ft east →, y_ft north ↑', nameLocation: 'middle', nameGap: 20, min: cx - half, max: cx + half, nameTextStyle: { fontSize: 10 }, axisLabel: { fontSize: 10, showMinLabel: false, showMaxLabel: false, formatter: (v) => fmt(v) } },
        yAxis: { type: 'value', min: cy - half, max: cy + half, axisLabel: { fontSize: 10, showMinLabel: false, showMaxLabel: false, formatter: (v) => fmt(v) } },
        tooltip: { trigger: 'item' },
        dataZoom: [{ type: 'inside', xAxisIndex: 0, filterMode: 'none' }, { type: 'inside', yAxisIndex: 0, filterMode: 'none' }],
      });
    }
    drawCampaign();
    if (scroll) $('run-section').scrollIntoView({ block: 'nearest' });
  }

  // ---- sensitivity -----------------------------------------------------------------------

  function sensitivity() {
    const cols = DATA.sensitivity;
    if (!cols || !cols.length) return;
    $('sensitivity-section').hidden = false;
    const get = (name) => { const c = cols.find((k) => k.name === name); return c ? c.values : null; };
    const n = cols[0].values.length;
    const metric = get('metric'), parameter = get('parameter'), p2 = get('parameter_2'), method = get('method');
    const sobol = !!get('S1'), morris = !!get('mu_star');
    const distinct = (arr) => [...new Set(arr.filter((v) => v !== null))];
    const fill = (select, list) => { for (const v of list) { const o = document.createElement('option'); o.value = v; o.textContent = v; select.appendChild(o); } };
    fill($('sensitivity-metric'), distinct(metric || []));
    if (method) { $('sensitivity-method-label').hidden = false; fill($('sensitivity-method'), distinct(method)); }
    const chart = echarts.init($('sensitivity'), null, { renderer: 'canvas' });
    charts.push(chart);
    const bars = (name, k, count, valueOf, confOf, colourOf) => ({
      name, type: 'custom', color: colourOf,
      renderItem: (params, api) => {
        const x = api.value(0), v = api.value(1), c = api.value(2);
        const band = api.size([1, 0])[0];
        const w = band * 0.7 / count;
        const cx = api.coord([x, 0])[0] + (k - (count - 1) / 2) * w;
        const top = api.coord([x, v])[1], base = api.coord([x, 0])[1];
        const children = [{ type: 'rect', shape: { x: cx - w * 0.4, y: Math.min(top, base), width: w * 0.8, height: Math.abs(base - top) }, style: { fill: colourOf } }];
        if (Number.isFinite(c) && c > 0) {
          const lo = api.coord([x, v - c])[1], hi = api.coord([x, v + c])[1];
          children.push({ type: 'line', shape: { x1: cx, y1: lo, x2: cx, y2: hi }, style: { stroke: '#222', lineWidth: 1 } });
          children.push({ type: 'line', shape: { x1: cx - w * 0.2, y1: lo, x2: cx + w * 0.2, y2: lo }, style: { stroke: '#222', lineWidth: 1 } });
          children.push({ type: 'line', shape: { x1: cx - w * 0.2, y1: hi, x2: cx + w * 0.2, y2: hi }, style: { stroke: '#222', lineWidth: 1 } });
        }
        return { type: 'group', children };
      },
      data: valueOf, encode: { x: 0, y: 1 },
    });
    function draw() {
      const m = $('sensitivity-metric').value, meth = method ? $('sensitivity-method').value : null;
      const rows = [];
      for (let r = 0; r < n; r++) {
        if (metric[r] !== m) continue;
        if (method && method[r] !== meth) continue;
        rows.push(r);
      }
      const first = rows.filter((r) => !p2 || p2[r] === null);
      const names = first.map((r) => parameter[r]);
      const series = [];
      const pick = (col, confCol) => { const v = get(col), c = confCol ? get(confCol) : null; return first.map((r, k) => [k, v[r], c ? c[r] : null]); };
      const kinds = sobol ? [['S1', 'S1_conf', '#1f77b4'], ['ST', 'ST_conf', '#ff7f0e']] : (morris ? [['mu_star', 'mu_star_conf', '#1f77b4'], ['sigma', null, '#9aa4b2']] : []);
      kinds.forEach(([v, c, colourOf], k) => { if (get(v)) series.push(bars(v, k, kinds.length, pick(v, c), c, colourOf)); });
      chart.setOption({
        animation: false,
        legend: { top: 0, textStyle: { fontSize: 11 } },
        grid: { left: 60, right: 20, top: 30, bottom: 70 },
        tooltip: { trigger: 'item', formatter: (p) => escapeHtml(names[p.data[0]]) + '<br>' + p.seriesName + ' = ' + fmt(p.data[1]) + (p.data[2] !== null ? ' ± ' + fmt(p.data[2]) : '') },
        xAxis: { type: 'category', data: names, axisLabel: { fontSize: 10, interval: 0, rotate: names.length > 4 ? 20 : 0 } },
        yAxis: { type: 'value', name: sobol ? 'index' : 'elementary effect', nameTextStyle: { fontSize: 10 }, axisLabel: { fontSize: 10 } },
        series,
      }, { notMerge: true });
      const notes = [];
      if (sobol) notes.push('First-order S1 and total ST Sobol indices of ' + m + ' with their confidence intervals (whiskers), as SALib reports them.');
      if (morris) notes.push('Morris screening of ' + m + ': mu_star (the mean absolute elementary effect, whiskers its confidence interval) and sigma (their spread).');
      const loo = get('loo_error');
      if (loo) { const r = rows.find((k) => loo[k] !== null); if (r !== undefined) notes.push('Leave-one-out error of the surrogate: ' + fmt(loo[r]) + '.'); }
      $('sensitivity-note').textContent = notes.join(' ');
      // Second-order indices, one cell per pair.
      const second = rows.filter((r) => p2 && p2[r] !== null);
      const box = $('sensitivity-second');
      box.replaceChildren();
      if (second.length && get('S2')) {
        const s2 = get('S2'), s2c = get('S2_conf');
        const ps = distinct(second.map((r) => parameter[r]).concat(second.map((r) => p2[r])));
        const table = document.createElement('table');
        const head = document.createElement('tr');
        head.appendChild(Object.assign(document.createElement('th'), { textContent: 'S2 of ' + m }));
        for (const p of ps) head.appendChild(Object.assign(document.createElement('th'), { textContent: p }));
        table.appendChild(head);
        for (const a of ps) {
          const tr = document.createElement('tr');
          tr.appendChild(Object.assign(document.createElement('th'), { textContent: a }));
          for (const b of ps) {
            const r = second.find((k) => parameter[k] === a && p2[k] === b);
            tr.appendChild(Object.assign(document.createElement('td'), { textContent: r === undefined ? '' : fmt(s2[r]) + (s2c && s2c[r] !== null ? ' ± ' + fmt(s2c[r]) : '') }));
          }
          table.appendChild(tr);
        }
        box.appendChild(table);
      }
    }
    // Every row, every column.
    const head = document.createElement('tr');
    for (const c of cols) head.appendChild(Object.assign(document.createElement('th'), { textContent: c.name }));
    document.querySelector('#sensitivity-table thead').replaceChildren(head);
    const body = document.createDocumentFragment();
    for (let r = 0; r < n; r++) {
      const tr = document.createElement('tr');
      for (const c of cols) {
        const v = c.values[r];
        tr.appendChild(Object.assign(document.createElement('td'), { textContent: v === null ? '' : (typeof v === 'number' ? fmt(v) : v), className: typeof v === 'string' ? 'text' : '' }));
      }
      body.appendChild(tr);
    }
    document.querySelector('#sensitivity-table tbody').replaceChildren(body);
    $('sensitivity-metric').addEventListener('change', draw);
    $('sensitivity-method').addEventListener('change', draw);
    draw();
  }

  // ---- campaign correlation --------------------------------------------------------------

  const campaignCharts = [];
  function setupCampaign() {
    const c = DATA.campaign;
    if (!c) return;
    $('campaign-section').hidden = false;
    const notes = [];
    if (c.note) notes.push('No correlation plot: ' + c.note + '.');
    if (c.skipped.length) notes.push(c.skipped.length + ' run(s) left out of the reduction (e.g. run ' + c.skipped[0][0] + ': ' + c.skipped[0][1] + ').');
    $('campaign-note').textContent = notes.join(' ');
    for (const g of c.groups) {
      const div = document.createElement('div');
      div.className = 'chart';
      $('campaign').appendChild(div);
      const chart = echarts.init(div, null, { renderer: 'canvas' });
      charts.push(chart);
      chart.on('click', (p) => { if (p.data && p.data[2] !== undefined) { const i = rowOf.get(p.data[2]); if (i !== undefined) showRun(i, false); } });
      campaignCharts.push({ chart, g });
    }
    drawCampaign();
  }
  function drawCampaign() {
    for (const { chart, g } of campaignCharts) {
      const order = [...new Set(g.run_id)];
      const mine = [], others = [];
      let top = 0;
      for (let k = 0; k < g.run_id.length; k++) {
        const i = rowOf.get(g.run_id[k]);
        const point = [g.x_ft[k], g.y_ft[k], g.run_id[k]];
        top = Math.max(top, g.x_ft[k], g.y_ft[k]);
        if (i !== undefined && selected[i]) mine.push(point); else others.push(point);
      }
      const colourOfRun = (id) => PALETTE[order.indexOf(id) % PALETTE.length];
      const stats = (g.slope !== undefined ? 'slope ' + g.slope.toFixed(5) + ', S = ' + g.standard_error_ft.toFixed(0) + ' ft' : 'too few points') +
        (g.report_slope !== undefined ? ' (the report: ' + g.report_slope + ', ' + g.report_standard_error_ft + ' ft)' : '');
      const end = top * 1.05 || 1;
      const series = [
        { name: 'other runs', type: 'scatter', data: others, symbolSize: 4, itemStyle: { color: GREY } },
        { name: 'selected runs', type: 'scatter', data: mine, symbolSize: 6, itemStyle: { color: (p) => (current >= 0 && p.data[2] === DATA.run_id[current] ? '#000' : colourOfRun(p.data[2])) } },
        { name: 'y = x', type: 'line', data: [[0, 0], [end, end]], showSymbol: false, silent: true, lineStyle: { type: 'dashed', color: '#555', width: 1 } },
      ];
      if (g.slope !== undefined) series.push({ name: 'least squares', type: 'line', data: [[0, 0], [end, end * g.slope]], showSymbol: false, silent: true, lineStyle: { color: '#d62728', width: 1 } });
      chart.setOption({
        animation: false,
        title: { text: g.figure + ': ' + g.parachute + ', ' + g.model, subtext: stats, left: 'center', textStyle: { fontSize: 13 }, subtextStyle: { fontSize: 11 } },
        grid: { left: 64, right: 20, top: 62, bottom: 44 },
        tooltip: { trigger: 'item', formatter: (p) => (p.data && p.data[2] !== undefined ? 'run ' + p.data[2] + '<br>Vz²/g = ' + fmt(p.data[0]) + ' ft<br>E/(dVw/dh) = ' + fmt(p.data[1]) + ' ft' : '') },
        xAxis: { type: 'value', name: 'Vz²/g (ft)', nameLocation: 'middle', nameGap: 26, min: 0, axisLabel: { fontSize: 10 } },
        yAxis: { type: 'value', name: 'E/(dVw/dh) (ft)', min: 0, axisLabel: { fontSize: 10 } },
        series,
      }, { notMerge: true });
    }
  }

  // ---- start -----------------------------------------------------------------------------

  let resolveReady;
  const ready = new Promise((resolve) => { resolveReady = resolve; });
  function start() {
    header();
    const select = $('colour-by');
    for (const c of colourChoices) {
      const o = document.createElement('option');
      o.value = c.name;
      o.textContent = c.name;
      select.appendChild(o);
    }
    if (colour) select.value = colour.name;
    select.addEventListener('change', () => setColour(select.value));
    $('clear-selection').addEventListener('click', () => {
      axes.forEach((c, j) => { if (intervals[j].length) parallel.dispatchAction({ type: 'axisAreaSelect', parallelAxisIndex: j, intervals: [] }, { silent: true }); });
      redrawCovers();
      onBrush();
    });
    $('copy-filter').addEventListener('click', copyFilter);
    $('helix-mode').addEventListener('change', () => { if (current >= 0) showRun(current, false); });
    window.addEventListener('resize', () => { for (const c of charts) c.resize(); });
    // In stages, each in its own task, so the parallel coordinates show (and take a brush)
    // before the rest is drawn.
    const first = DATA.trajectories.runs.length ? rowOf.get(DATA.trajectories.runs[0].run_id) : undefined;
    const settle = () => (drawn < changes || snapping ? setTimeout(settle, 20) : resolveReady(true));
    const stages = [
      drawParallel,
      () => { setupScatter(); setupCampaign(); recompute(); },
      sensitivity,
      () => { if (first !== undefined && current < 0) showRun(first, false); },
      settle,
    ];
    const next = () => {
      const stage = stages.shift();
      try {
        stage();
      } catch (e) {
        fail(e && e.message ? e.message : String(e));
        throw e;
      }
      if (stages.length) setTimeout(next, 0);
    };
    next();
  }

  // For scripts (the browser test) and the curious: read and drive the page.
  window.chutesweepView = {
    ready,
    idle: () => drawn >= changes && !snapping,
    runCount: () => N,
    axes: () => axes.map((c, j) => ({ index: j, name: c.name, kind: c.kind, missingAt: c.kind === 'number' ? (c.hasMissing ? c.sentinel : null) : (c.hasMissing ? 0 : null) })),
    brushes: () => intervals.map((ivs, j) => ({ name: axes[j].name, intervals: ivs })).filter((b) => b.intervals.length),
    selectedRunIds: () => selectedRows.map((i) => DATA.run_id[i]),
    echartsActiveRunIds: () => {
      const model = parallel.getModel().getSeriesByIndex(0);
      const rows = brushed ? model.getRawIndicesByActiveState('active') : selectedRows;
      return rows.map((i) => DATA.run_id[i]).sort((a, b) => a - b);
    },
    tableRunIds: () => [...document.querySelectorAll('#runs tbody tr')].map((tr) => Number(tr.dataset.run)),
    filterText,
    // Viewport coordinates (CSS pixels) of `value` on axis `j`.
    axisPoint: (j, value) => {
      const cs = parallel.getModel().getComponent('parallel').coordinateSystem;
      const p = cs.dataToPoint(value, cs.dimensions[j]);
      const box = $('parallel').getBoundingClientRect();
      return { x: box.left + p[0], y: box.top + p[1] };
    },
    // Runs drawn as a line through every axis (a missing value on its band).
    linesDrawn: () => {
      const data = parallel.getModel().getSeriesByIndex(0).getData();
      let n = 0;
      for (let k = 0; k < data.count(); k++) {
        const el = data.getItemGraphicEl(k);
        if (el && el.shape && el.shape.points && el.shape.points.length === axes.length) n++;
      }
      return n;
    },
    showRun: (runId) => { const i = rowOf.get(runId); if (i !== undefined) showRun(i, false); return held.has(runId); },
  };
  try {
    start();
  } catch (e) {
    fail(e && e.message ? e.message : String(e));
    throw e;
  }
})();
