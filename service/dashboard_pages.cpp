#include "service/dashboard_pages.hpp"

namespace quadtune {

namespace {

// The pages carry no data: the script fills them from /api/..., so a page never shows a
// value the API does not give a script too.
constexpr std::string_view kQueuePage = R"html(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>quadtune: queue</title>
<link rel="stylesheet" href="/static/dashboard.css">
<script src="/static/dashboard.js" defer></script>
</head>
<body data-page="queue">
<header><a class="brand" href="/">quadtune</a> <span id="store" class="muted"></span>
<span id="live" class="muted"></span></header>
<main>
<h1>Queue</h1>
<nav id="filters" class="filters"></nav>
<table id="jobs" class="jobs">
<thead><tr><th>id</th><th>name</th><th>status</th><th>progress</th><th>best L</th>
<th>elapsed</th><th>ETA</th><th>worker</th><th>attempts</th><th>note</th></tr></thead>
<tbody></tbody>
</table>
<p id="empty" class="muted" hidden>No jobs.</p>
<nav class="pager"><button id="prev" type="button">newer</button>
<span id="page-info" class="muted"></span>
<button id="next" type="button">older</button></nav>
<section id="reports-section" hidden><h2>Study reports</h2><ul id="reports"></ul></section>
<section id="submit-section" hidden>
<h2>Submit a job</h2>
<p class="muted">The job file's text, checked as <code>quadtune submit</code> checks it.
Relative paths in it resolve against the folder <code>quadtune serve</code> was started in.</p>
<textarea id="submit-text" rows="12" spellcheck="false"></textarea>
<div class="row"><label>name <input id="submit-name" placeholder="(the job's name)"></label>
<label>priority <input id="submit-priority" type="number" value="0"></label>
<button id="submit-button" type="button">submit</button></div>
<p id="submit-result"></p>
</section>
<p id="error" class="error" hidden></p>
</main>
</body>
</html>
)html";

constexpr std::string_view kJobPage = R"html(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>quadtune: job</title>
<link rel="stylesheet" href="/static/dashboard.css">
<script src="/static/dashboard.js" defer></script>
</head>
<body data-page="job">
<header><a class="brand" href="/">quadtune</a> <a href="/">queue</a>
<span id="live" class="muted"></span></header>
<main>
<h1 id="title">job</h1>
<section id="verdict" class="verdict" hidden><p id="verdict-headline"></p>
<pre id="verdict-lines"></pre><ul id="verdict-warnings"></ul></section>
<div id="summary" class="cards"></div>
<p id="job-error" class="error" hidden></p>
<div class="row"><button id="cancel" type="button" hidden>cancel this job</button>
<span id="cancel-result"></span></div>
<section><h2>Convergence</h2>
<p class="muted" id="plot-note">best-so-far L against evaluations; each batch's costs as a
box (quartiles) and whisker (min to max)</p>
<svg id="convergence" class="plot" viewBox="0 0 900 340" role="img"
 aria-label="convergence plot"></svg></section>
<section id="front-section" hidden><h2>Front</h2>
<p class="muted" id="front-note"></p>
<svg id="front" class="plot" viewBox="0 0 900 340" role="img"
 aria-label="Pareto front"></svg></section>
<section><h2>Scenarios</h2><table id="scenarios" class="small"><thead><tr><th>scenario</th>
<th>weight</th><th>L (tuned)</th><th>diverged</th></tr></thead><tbody></tbody></table></section>
<section><h2>Gains</h2><table id="gains" class="small"><thead><tr><th>gain</th><th>free</th>
<th>base</th><th>tuned</th><th>change</th></tr></thead><tbody></tbody></table></section>
<section id="validation-section" hidden><h2>Validation</h2>
<table id="validation" class="small"><thead><tr><th>held-out runs</th><th>tuned</th>
<th>base</th></tr></thead><tbody></tbody></table>
<svg id="histogram" class="plot" viewBox="0 0 900 220" role="img"
 aria-label="histogram of L over the held-out runs"></svg></section>
<section id="downloads-section"><h2>Downloads</h2><ul id="downloads"></ul></section>
<section><h2>Log</h2><pre id="log"></pre></section>
<section><h2>Job file</h2><pre id="job-toml"></pre></section>
<ul id="problems" class="error"></ul>
<p id="error" class="error" hidden></p>
</main>
</body>
</html>
)html";

constexpr std::string_view kCss = R"css(
:root { --fg: #1d2430; --muted: #6b7280; --line: #d9dde3; --bg: #ffffff; --band: #f4f6f8;
  --accent: #2f6fb3; --ok: #2e7d32; --bad: #c62828; --warn: #b26a00; }
* { box-sizing: border-box; }
body { margin: 0; font: 14px/1.45 system-ui, -apple-system, "Segoe UI", sans-serif;
  color: var(--fg); background: var(--bg); }
header { padding: 10px 24px; border-bottom: 1px solid var(--line); display: flex; gap: 16px;
  align-items: baseline; }
header .brand { font-weight: 700; color: var(--fg); text-decoration: none; font-size: 16px; }
main { padding: 8px 24px 40px; max-width: 1240px; }
h1 { font-size: 20px; margin: 12px 0; } h2 { font-size: 16px; margin: 22px 0 8px; }
a { color: var(--accent); }
.muted { color: var(--muted); } .error { color: var(--bad); white-space: pre-wrap; }
table { border-collapse: collapse; width: 100%; }
th, td { text-align: left; padding: 5px 8px; border-bottom: 1px solid var(--line);
  vertical-align: middle; }
th { font-weight: 600; background: var(--band); }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
table.small { width: auto; min-width: 420px; }
.status { display: inline-block; padding: 1px 8px; border-radius: 10px; font-size: 12px;
  font-weight: 600; background: var(--band); }
.status-running { background: #e3eefb; color: var(--accent); }
.status-stopping { background: #fff2dc; color: var(--warn); }
.status-done { background: #e5f3e6; color: var(--ok); }
.status-failed { background: #fbe5e5; color: var(--bad); }
.status-cancelled { background: #eceff1; color: var(--muted); }
.bar { width: 160px; height: 10px; background: var(--band); border: 1px solid var(--line);
  border-radius: 5px; overflow: hidden; display: inline-block; vertical-align: middle; }
.bar .fill { height: 100%; background: var(--accent); width: 0; transition: width .4s; }
.progress-text { margin-left: 8px; font-variant-numeric: tabular-nums; }
.note { max-width: 320px; overflow: hidden; text-overflow: ellipsis; white-space: nowrap;
  color: var(--muted); }
.filters { display: flex; gap: 6px; margin: 4px 0 10px; }
.filters button, .pager button, .row button { font: inherit; padding: 3px 10px;
  border: 1px solid var(--line); background: var(--bg); border-radius: 4px; cursor: pointer; }
.filters button.active { background: var(--accent); color: #fff; border-color: var(--accent); }
.pager { display: flex; gap: 12px; align-items: center; margin: 10px 0; }
.cards { display: flex; flex-wrap: wrap; gap: 10px; margin: 8px 0; }
.card { border: 1px solid var(--line); border-radius: 6px; padding: 6px 12px; min-width: 120px; }
.card .k { color: var(--muted); font-size: 12px; } .card .v { font-size: 16px; font-weight: 600; }
.row { display: flex; gap: 12px; align-items: center; margin: 8px 0; }
.verdict { border: 1px solid var(--line); border-left: 6px solid var(--ok); border-radius: 6px;
  padding: 6px 14px; margin: 8px 0; }
.verdict.refused { border-left-color: var(--bad); background: #fdf3f3; }
.verdict p { font-weight: 600; margin: 4px 0; } .verdict pre { margin: 4px 0; white-space: pre-wrap; }
.verdict ul { color: var(--bad); font-weight: 600; margin: 4px 0; padding-left: 18px; }
svg.plot { width: 100%; max-width: 900px; height: auto; border: 1px solid var(--line);
  border-radius: 4px; background: #fff; }
svg .axis { stroke: #9aa3ad; stroke-width: 1; } svg .grid { stroke: #eceff2; stroke-width: 1; }
svg text { font: 11px system-ui, sans-serif; fill: #4b5563; }
svg .best-line { fill: none; stroke: var(--accent); stroke-width: 2; }
svg .pt-best { fill: var(--accent); }
svg .pt-front { fill: var(--accent); } svg .pt-knee { fill: #D55E00; } svg .pt-base { fill: #1d2430; }
svg .spread { fill: #bcd0ea; stroke: none; }
svg .whisker { stroke: #c9d3df; stroke-width: 1; stroke-opacity: 0.6; }
svg .median { stroke: #7f95b3; stroke-width: 1.5; }
svg .hist-bar { fill: #8fb1da; }
pre { background: var(--band); padding: 10px; border-radius: 4px; overflow: auto;
  max-height: 360px; font-size: 12px; }
textarea { width: 100%; font: 12px ui-monospace, monospace; }
)css";

constexpr std::string_view kJs = R"js('use strict';
// quadtune dashboard: every value on the pages comes from the JSON API (/api/...).
const POLL_MS = 2000;
const $ = (sel, root = document) => root.querySelector(sel);
const SVG_NS = 'http://www.w3.org/2000/svg';

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v; else if (k === 'text') e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}
function svg(tag, attrs = {}) {
  const e = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  return e;
}
function num(x, digits = 6) {
  if (x === null || x === undefined || Number.isNaN(x)) return '-';
  if (Number.isInteger(x) && Math.abs(x) < 1e7) return String(x);
  const s = Number(x).toPrecision(digits);
  if (s.includes('e')) return s.replace(/\.?0+e/, 'e');
  return s.includes('.') ? s.replace(/\.?0+$/, '') : s;
}
function dur(s) {
  if (s === null || s === undefined) return '-';
  s = Math.round(s);
  if (s < 60) return s + ' s';
  if (s < 3600) return Math.floor(s / 60) + ' min ' + (s % 60) + ' s';
  return Math.floor(s / 3600) + ' h ' + Math.floor((s % 3600) / 60) + ' min';
}
async function api(path) {
  const r = await fetch(path, {cache: 'no-store'});
  const body = await r.json();
  if (!r.ok) throw new Error(body.error || r.statusText);
  return body;
}
function token() {
  let t = sessionStorage.getItem('quadtune-token');
  if (!t) {
    t = window.prompt('Token (quadtune serve --token)') || '';
    if (t) sessionStorage.setItem('quadtune-token', t);
  }
  return t;
}
async function post(path, body) {
  const r = await fetch(path, {method: 'POST', body: body || '',
    headers: {'Authorization': 'Bearer ' + token(), 'Content-Type': 'text/plain'}});
  const j = await r.json();
  if (r.status === 403) sessionStorage.removeItem('quadtune-token');
  if (!r.ok) throw new Error(j.error || r.statusText);
  return j;
}
function showError(e) {
  const p = $('#error');
  if (!p) return;
  p.hidden = !e;
  p.textContent = e ? String(e.message || e) : '';
}
function live(ok) {
  const l = $('#live');
  if (l) l.textContent = ok ? 'updated ' + new Date().toLocaleTimeString() : 'not updating';
}
// "done / planned", as `quadtune status` shows it; "-" before the run reported anything.
function progressText(j) {
  if (j.status === 'queued' || (j.progress_evaluations === 0 && j.best_cost === null)) return '-';
  return j.progress_evaluations + (j.planned_evaluations > 0 ? ' / ' + j.planned_evaluations : '');
}
function statusBadge(job) {
  const s = job.display_status || job.status;
  return el('span', {class: 'status status-' + s, text: s});
}

// --- the queue ---------------------------------------------------------------------------

function queuePage() {
  const state = {status: '', offset: 0, limit: 50};
  const statuses = ['', 'queued', 'running', 'done', 'failed', 'cancelled'];
  async function refresh() {
    try {
      const q = new URLSearchParams({offset: state.offset, limit: state.limit});
      if (state.status) q.set('status', state.status);
      const page = await api('/api/jobs?' + q);
      renderFilters(page.counts);
      renderJobs(page);
      const reports = await api('/api/reports');
      renderReports(reports);
      showError(null);
      live(true);
    } catch (e) { showError(e); live(false); }
  }
  function renderFilters(counts) {
    const nav = $('#filters');
    nav.replaceChildren();
    let all = 0;
    for (const s of statuses.slice(1)) all += counts[s] || 0;
    for (const s of statuses) {
      const b = el('button', {type: 'button', 'data-status': s,
        text: (s || 'all') + ' (' + (s ? counts[s] || 0 : all) + ')'});
      if (s === state.status) b.classList.add('active');
      b.addEventListener('click', () => { state.status = s; state.offset = 0; refresh(); });
      nav.append(b);
    }
  }
  function renderJobs(page) {
    const tbody = $('#jobs tbody');
    tbody.replaceChildren();
    for (const j of page.jobs) {
      const fill = el('div', {class: 'fill'});
      if (j.progress !== null) fill.style.width = (100 * j.progress).toFixed(1) + '%';
      const text = progressText(j);
      const tr = el('tr', {'data-job-id': j.id, 'data-status': j.status},
        el('td', {class: 'num'}, el('a', {href: '/jobs/' + j.id, text: String(j.id)})),
        el('td', {}, el('a', {href: '/jobs/' + j.id, text: j.name})),
        el('td', {}, statusBadge(j)),
        el('td', {class: 'progress'}, el('span', {class: 'bar'}, fill),
           el('span', {class: 'progress-text', text: text})),
        el('td', {class: 'num best', text: num(j.best_cost)}),
        el('td', {class: 'num', text: dur(j.elapsed_s)}),
        el('td', {class: 'num eta', text: dur(j.eta_s)}),
        el('td', {class: 'worker', text: j.worker_id || '-'}),
        el('td', {class: 'num', text: String(j.attempts)}),
        el('td', {class: 'note', title: j.error, text: j.error}));
      tbody.append(tr);
    }
    $('#empty').hidden = page.jobs.length > 0;
    const last = Math.min(page.total, state.offset + page.jobs.length);
    $('#page-info').textContent = page.total ?
      (state.offset + 1) + '-' + last + ' of ' + page.total : '';
    $('#prev').disabled = state.offset === 0;
    $('#next').disabled = last >= page.total;
  }
  function renderReports(reports) {
    $('#reports-section').hidden = reports.length === 0;
    const ul = $('#reports');
    ul.replaceChildren(...reports.map(r => el('li', {},
      el('a', {href: r.href, text: '#' + r.id + ' ' + r.title}),
      el('span', {class: 'muted', text: ' ' + new Date(r.created_at * 1000).toLocaleString()}))));
  }
  $('#prev').addEventListener('click', () => {
    state.offset = Math.max(0, state.offset - state.limit); refresh(); });
  $('#next').addEventListener('click', () => { state.offset += state.limit; refresh(); });
  api('/api/info').then(info => {
    $('#store').textContent = info.store + (info.writable ? '' : ' (read-only)');
    $('#submit-section').hidden = !info.writable;
  }).catch(showError);
  $('#submit-button').addEventListener('click', async () => {
    const out = $('#submit-result');
    try {
      const q = new URLSearchParams();
      if ($('#submit-name').value) q.set('name', $('#submit-name').value);
      q.set('priority', $('#submit-priority').value || '0');
      const r = await post('/api/jobs?' + q, $('#submit-text').value);
      out.className = ''; out.textContent = r.message; refresh();
    } catch (e) { out.className = 'error'; out.textContent = e.message; }
  });
  refresh();
  setInterval(refresh, POLL_MS);
}

// --- one job -----------------------------------------------------------------------------

function ticks(lo, hi, n) {
  const span = hi - lo || 1;
  const step0 = span / n, mag = Math.pow(10, Math.floor(Math.log10(step0)));
  const step = [1, 2, 5, 10].map(m => m * mag).find(s => s >= step0);
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) out.push(v);
  return out;
}

function drawAxes(plot, box, x, y, xs, ys, xlabel, ylabel) {
  for (const v of ys) {
    plot.append(svg('line', {class: 'grid', x1: box.l, x2: box.r, y1: y(v), y2: y(v)}));
    const t = svg('text', {x: box.l - 6, y: y(v) + 4, 'text-anchor': 'end'});
    t.textContent = num(v, 4); plot.append(t);
  }
  for (const v of xs) {
    const t = svg('text', {x: x(v), y: box.b + 16, 'text-anchor': 'middle'});
    t.textContent = num(v, 4); plot.append(t);
  }
  plot.append(svg('line', {class: 'axis', x1: box.l, x2: box.r, y1: box.b, y2: box.b}));
  plot.append(svg('line', {class: 'axis', x1: box.l, x2: box.l, y1: box.t, y2: box.b}));
  const xl = svg('text', {x: (box.l + box.r) / 2, y: box.b + 32, 'text-anchor': 'middle'});
  xl.textContent = xlabel; plot.append(xl);
  const yl = svg('text', {x: 14, y: (box.t + box.b) / 2, 'text-anchor': 'middle',
    transform: 'rotate(-90 14 ' + (box.t + box.b) / 2 + ')'});
  yl.textContent = ylabel; plot.append(yl);
}

function drawConvergence(plot, h) {
  plot.replaceChildren();
  const box = {l: 70, r: 885, t: 12, b: 295};
  const pts = h.points, sp = h.spread;
  if (pts.length === 0) {
    const t = svg('text', {x: 450, y: 170, 'text-anchor': 'middle'});
    t.textContent = 'no evaluations yet'; plot.append(t); return;
  }
  const maxE = Math.max(...pts.map(p => p.evaluations), ...sp.map(s => s.evaluations), 1);
  // Penalised candidates cost millions; the axis shows the bulk of the batches, and boxes
  // and whiskers above it are cut at the top edge.
  const ylo = Math.min(...pts.map(p => p.best), ...sp.map(s => s.min));
  const uppers = sp.map(s => s.q3).sort((a, b) => a - b);
  const upper = uppers.length ? uppers[Math.floor(0.9 * (uppers.length - 1))] : ylo;
  let yhi = Math.max(pts[0].best, upper);
  if (!(yhi > ylo)) yhi = ylo + Math.abs(ylo) * 0.01 + 1e-9;
  const pad = 0.05 * (yhi - ylo);
  const lo = ylo - pad, hi = yhi + pad;
  const x = v => box.l + (box.r - box.l) * v / maxE;
  const y = v => box.b - (box.b - box.t) * (Math.min(Math.max(v, lo), hi) - lo) / (hi - lo);
  drawAxes(plot, box, x, y, ticks(0, maxE, 8), ticks(lo, hi, 6), 'evaluations', 'L');
  const w = Math.max(1.5, Math.min(10, 0.6 * (box.r - box.l) / Math.max(sp.length, 1)));
  for (const s of sp) {
    const cx = x(s.evaluations);
    plot.append(svg('line', {class: 'whisker', x1: cx, x2: cx, y1: y(s.max), y2: y(s.min)}));
    plot.append(svg('rect', {class: 'spread', x: cx - w / 2, width: w, y: y(s.q3),
      height: Math.max(0.5, y(s.q1) - y(s.q3))}));
    plot.append(svg('line', {class: 'median', x1: cx - w / 2, x2: cx + w / 2,
      y1: y(s.median), y2: y(s.median)}));
  }
  let d = '';
  pts.forEach((p, i) => { d += (i ? ' L' : 'M') + x(p.evaluations).toFixed(1) + ' ' + y(p.best).toFixed(1); });
  plot.append(svg('path', {class: 'best-line', d}));
  for (const p of pts) {
    const c = svg('circle', {class: 'pt-best', cx: x(p.evaluations), cy: y(p.best), r: 2.5,
      'data-evaluations': p.evaluations, 'data-best': p.best});
    const title = svg('title');
    title.textContent = p.evaluations + ' evaluations: best L ' + num(p.best);
    c.append(title);
    plot.append(c);
  }
}

// A Pareto run (docs/pareto.md): the hypervolume of the front so far against generations.
function drawHypervolume(plot, p) {
  plot.replaceChildren();
  const box = {l: 70, r: 885, t: 12, b: 295};
  const g = p.generations;
  if (g.length === 0) {
    const t = svg('text', {x: 450, y: 170, 'text-anchor': 'middle'});
    t.textContent = 'no generation yet'; plot.append(t); return;
  }
  const maxE = Math.max(...g.map(r => r.evaluations), 1);
  let lo = Math.min(...g.map(r => r.hypervolume)), hi = Math.max(...g.map(r => r.hypervolume));
  if (!(hi > lo)) hi = lo + Math.abs(lo) * 0.01 + 1e-9;
  const pad = 0.05 * (hi - lo); lo -= pad; hi += pad;
  const x = v => box.l + (box.r - box.l) * v / maxE;
  const y = v => box.b - (box.b - box.t) * (v - lo) / (hi - lo);
  drawAxes(plot, box, x, y, ticks(0, maxE, 8), ticks(lo, hi, 6), 'evaluations', 'hypervolume');
  let d = '';
  g.forEach((r, i) => { d += (i ? ' L' : 'M') + x(r.evaluations).toFixed(1) + ' ' + y(r.hypervolume).toFixed(1); });
  plot.append(svg('path', {class: 'best-line', d}));
  for (const r of g) {
    const c = svg('circle', {class: 'pt-best', cx: x(r.evaluations), cy: y(r.hypervolume), r: 2.5,
      'data-evaluations': r.evaluations, 'data-hypervolume': r.hypervolume});
    const title = svg('title');
    title.textContent = 'generation ' + r.generation + ': hypervolume ' + num(r.hypervolume) + ', ' + r.front_size + ' points';
    c.append(title); plot.append(c);
  }
}

// The front's first two objectives (the pairs of a larger front would need a grid: front.svg has it).
function drawFront(plot, f) {
  plot.replaceChildren();
  const box = {l: 70, r: 885, t: 12, b: 295};
  const pts = f.points.concat(f.base ? [f.base] : []);
  if (pts.length === 0) return;
  let [xlo, xhi] = [Math.min(...pts.map(p => p[0])), Math.max(...pts.map(p => p[0]))];
  let [ylo, yhi] = [Math.min(...pts.map(p => p[1])), Math.max(...pts.map(p => p[1]))];
  if (!(xhi > xlo)) xhi = xlo + Math.abs(xlo) * 0.01 + 1e-9;
  if (!(yhi > ylo)) yhi = ylo + Math.abs(ylo) * 0.01 + 1e-9;
  const px = 0.05 * (xhi - xlo), py = 0.05 * (yhi - ylo);
  xlo -= px; xhi += px; ylo -= py; yhi += py;
  const x = v => box.l + (box.r - box.l) * (v - xlo) / (xhi - xlo);
  const y = v => box.b - (box.b - box.t) * (v - ylo) / (yhi - ylo);
  drawAxes(plot, box, x, y, ticks(xlo, xhi, 8), ticks(ylo, yhi, 6), f.objectives[0], f.objectives[1]);
  const mark = (p, cls, r, text) => {
    const c = svg('circle', {class: cls, cx: x(p[0]), cy: y(p[1]), r});
    const title = svg('title'); title.textContent = text; c.append(title); plot.append(c);
  };
  f.points.forEach((p, i) => mark(p, i === f.knee ? 'pt-knee' : 'pt-front', i === f.knee ? 5 : 3,
    'point ' + i + (i === f.knee ? ' (knee)' : '') + ': ' + f.objectives.map((n, k) => n + ' ' + num(p[k])).join(', ')));
  if (f.base) mark(f.base, 'pt-base', 4, 'base gains: ' + f.objectives.map((n, k) => n + ' ' + num(f.base[k])).join(', '));
}

function drawHistogram(plot, hist) {
  plot.replaceChildren();
  if (!hist || !hist.counts || hist.counts.length === 0) return;
  const box = {l: 70, r: 885, t: 10, b: 180};
  const e = hist.edges, c = hist.counts, maxC = Math.max(...c, 1);
  const x = v => box.l + (box.r - box.l) * (v - e[0]) / ((e[e.length - 1] - e[0]) || 1);
  const y = v => box.b - (box.b - box.t) * v / maxC;
  drawAxes(plot, box, x, y, ticks(e[0], e[e.length - 1], 6), ticks(0, maxC, 4),
    'L over the held-out runs', 'runs');
  c.forEach((n, i) => plot.append(svg('rect', {class: 'hist-bar', x: x(e[i]) + 0.5,
    width: Math.max(0.5, x(e[i + 1]) - x(e[i]) - 1), y: y(n), height: box.b - y(n)})));
}

function card(k, v) {
  return el('div', {class: 'card'}, el('div', {class: 'k', text: k}), el('div', {class: 'v', text: v}));
}

function jobPage() {
  const id = Number(location.pathname.split('/')[2]);
  let timer = null, writable = false;
  async function refresh() {
    try {
      const [j, h] = await Promise.all([api('/api/jobs/' + id), api('/api/jobs/' + id + '/history')]);
      render(j, h);
      showError(null);
      live(true);
      if (['done', 'failed', 'cancelled'].includes(j.status) && timer) {
        clearInterval(timer); timer = null; $('#live').textContent = 'finished';
      }
    } catch (e) { showError(e); live(false); }
  }
  function render(j, h) {
    document.title = 'quadtune: job ' + j.id + ' ' + j.name;
    $('#title').replaceChildren('job ' + j.id + ' \u2018' + j.name + '\u2019 ', statusBadge(j));
    const cards = [card('evaluations', progressText(j)), card('best L', num(j.best_cost)),
      card('elapsed', dur(j.elapsed_s)), card('ETA', dur(j.eta_s)),
      card('attempts', String(j.attempts)), card('worker', j.worker_id || '-')];
    if (j.best) {
      cards.push(card('base gains L', num(j.best.base_cost)));
      if (j.best.improvement_percent !== undefined)
        cards.push(card('improvement', num(j.best.improvement_percent, 3) + ' %'));
    }
    if (j.controller) cards.push(card('controller / optimizer', j.controller + ' / ' + j.algorithm));
    $('#summary').replaceChildren(...cards);
    $('#job-error').hidden = !j.error;
    $('#job-error').textContent = j.error ? (j.status === 'failed' ? 'failed: ' : '') + j.error : '';
    $('#cancel').hidden = !writable || ['done', 'failed', 'cancelled'].includes(j.status);
    const stopped = j.stop_sentence ? '. Stopped: ' + j.stop_sentence : '';
    $('#front-section').hidden = !(h.pareto && h.pareto.front);
    if (h.pareto) {
      drawHypervolume($('#convergence'), h.pareto);
      $('#plot-note').textContent = 'hypervolume of the front so far against evaluations, one point per generation (' +
        h.rows + ' generations; reference point ' + h.pareto.reference.map(v => num(v, 4)).join(', ') + ')' + stopped;
      if (h.pareto.front) {
        drawFront($('#front'), h.pareto.front);
        $('#front-note').textContent = h.pareto.front.points.length + ' non-dominated gain sets; the knee (best.json) ' +
          'larger, the base gains in black; front.csv lists every point';
      }
    } else {
      drawConvergence($('#convergence'), h);
      $('#plot-note').textContent = 'best-so-far L against evaluations (' + h.rows + ' history rows' +
        (h.downsampled ? ', downsampled to ' + h.points.length + ' points' : '') +
        '); each batch\u2019s costs as a box (quartiles) and whisker (min to max)' + stopped;
    }
    $('#scenarios tbody').replaceChildren(...j.scenarios.map(s => el('tr', {},
      el('td', {text: s.label}), el('td', {class: 'num', text: num(s.weight, 4)}),
      el('td', {class: 'num', text: num(s.L)}),
      el('td', {text: s.diverged === undefined ? '-' : (s.diverged ? 'yes' : 'no')}))));
    $('#gains tbody').replaceChildren(...j.gains.map(g => el('tr', {'data-gain': g.name},
      el('td', {text: g.name}), el('td', {text: g.free ? 'free' : ''}),
      el('td', {class: 'num', text: num(g.base)}),
      el('td', {class: 'num tuned', text: num(g.tuned)}),
      el('td', {class: 'num', text: g.tuned === null || !g.base ? '-' :
        num(100 * (g.tuned - g.base) / Math.abs(g.base), 3) + ' %'}))));
    const vd = j.verdict;
    $('#verdict').hidden = !vd;
    if (vd) {
      $('#verdict').className = 'verdict' + (vd.comparison.refused ? ' refused' : '');
      $('#verdict-headline').textContent = 'validation ' + vd.comparison.headline;
      $('#verdict-lines').textContent = vd.comparison.lines.join('\n');
      $('#verdict-warnings').replaceChildren(...vd.comparison.warnings.map(w => el('li', {text: w})));
    }
    const v = j.validation;
    $('#validation-section').hidden = !v;
    if (v) {
      const b = v.base || {};
      const pct = x => x === null || x === undefined ? '-' : num(100 * x, 3) + ' %';
      const rows = [['runs', v.runs, b.runs], ['failures', v.failures, b.failures],
        ['failure bound (95 %)', pct(v.failure_upper_95), pct(b.failure_upper_95)],
        ['median L', num(v.median_L), num(b.median_L)], ['worst L', num(v.worst_L), num(b.worst_L)],
        ['infeasible samples', pct(v.infeasible_fraction), pct(b.infeasible_fraction)],
        ['seed', v.seed, v.seed]];
      $('#validation tbody').replaceChildren(...rows.map(r => el('tr', {},
        el('td', {text: r[0]}), el('td', {class: 'num', text: r[1] === undefined ? '-' : String(r[1])}),
        el('td', {class: 'num', text: v.base && r[2] !== undefined ? String(r[2]) : '-'}))));
      drawHistogram($('#histogram'), v.histogram_L);
    }
    $('#downloads').replaceChildren(...j.downloads.map(d =>
      el('li', {}, el('a', {href: d.href, text: d.label}))),
      ...(j.export_refused ? [el('li', {class: 'error', text: 'exports refused: ' + j.export_refused})] : []));
    $('#downloads-section').hidden = j.downloads.length === 0 && !j.export_refused;
    $('#log').textContent = j.log_tail || '(no log yet)';
    $('#job-toml').textContent = j.job_toml;
    $('#problems').replaceChildren(...j.problems.map(p => el('li', {text: p})));
  }
  $('#cancel').addEventListener('click', async () => {
    try {
      const r = await post('/api/jobs/' + id + '/cancel');
      $('#cancel-result').textContent = r.message; refresh();
    } catch (e) { $('#cancel-result').textContent = e.message; }
  });
  api('/api/info').then(info => { writable = info.writable; }).catch(showError).then(refresh);
  timer = setInterval(refresh, POLL_MS);
}

document.addEventListener('DOMContentLoaded', () => {
  const page = document.body.dataset.page;
  if (page === 'queue') queuePage(); else if (page === 'job') jobPage();
});
)js";

}  // namespace

std::string_view queue_page_html() { return kQueuePage; }
std::string_view job_page_html() { return kJobPage; }
std::string_view dashboard_css() { return kCss; }
std::string_view dashboard_js() { return kJs; }

}  // namespace quadtune
