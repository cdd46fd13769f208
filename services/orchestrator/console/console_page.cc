// The console page: one self-contained HTML document (no external scripts, styles or fonts, so it works on an
// air-gapped cell). It polls /api/tasks and /api/task every 2 s.
#include "services/orchestrator/console/task_console.h"

namespace exs2d::orchestrator::console {

const char* ConsolePage() {
  return R"HTML(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>ExS2D console</title>
<meta name="viewport" content="width=device-width, initial-scale=1">
<style>
body{font:14px/1.4 system-ui,sans-serif;margin:0;background:#f4f5f7;color:#1d2430}
header{background:#1d2430;color:#fff;padding:10px 18px;display:flex;gap:18px;align-items:center}
header h1{font-size:17px;margin:0}header a{color:#9cc3ff}
main{display:grid;grid-template-columns:minmax(340px,38%) 1fr;gap:14px;padding:14px}
section{background:#fff;border-radius:6px;padding:12px;box-shadow:0 1px 2px #0002}
h2{font-size:15px;margin:0 0 8px}table{border-collapse:collapse;width:100%}
td,th{padding:4px 6px;border-bottom:1px solid #e3e6ea;text-align:left;font-size:13px}
tr.task{cursor:pointer}tr.task:hover,tr.sel{background:#e8f0fe}
.st{font-weight:600}.SUCCEEDED{color:#18794e}.PARTIAL{color:#b26a00}.FAILED,.INTERRUPTED{color:#c62828}.RUNNING{color:#1565c0}
.CANCELLED{color:#8d6e00}.QUEUED{color:#555}
#thumb{max-width:100%;border-radius:4px;background:#ddd;min-height:120px}
.grid2{display:grid;grid-template-columns:1fr 1fr;gap:12px}
.level{display:flex;gap:6px;flex-wrap:wrap;margin:4px 0}.level b{width:58px;font-size:12px;color:#666}
.node{border:1px solid #9aa5b1;border-radius:4px;padding:2px 6px;font-size:12px;background:#fafbfc}
.node.done{background:#d7f5e3;border-color:#18794e}.node.failed{background:#fde0e0;border-color:#c62828}
.tl td{text-align:center}.tl td.arm{text-align:left;font-weight:600}
.cell{border-radius:3px;padding:2px 4px;font-size:12px}.COMPLETED{background:#d7f5e3}.IDLE{color:#999}
.STOPPED,.FAULTED{background:#fde0e0}.bar{height:12px;background:#5b8def;border-radius:2px}
input,select{font:inherit;padding:3px 6px}.muted{color:#777}
</style></head><body>
<header><h1>ExS2D cell console</h1><span class="muted" id="clock"></span>
<a href="/metrics">metrics</a><span class="muted">read-only</span></header>
<main>
<section><h2>Tasks</h2>
<div style="display:flex;gap:8px;margin-bottom:8px">
<select id="status"><option value="">all statuses</option><option>RUNNING</option><option>QUEUED</option>
<option>SUCCEEDED</option><option>PARTIAL</option><option>FAILED</option><option>CANCELLED</option><option>INTERRUPTED</option></select>
<input id="filter" placeholder="filter: id or instruction" style="flex:1"></div>
<table><thead><tr><th>task</th><th>status</th><th>rounds</th><th>reward</th><th>instruction</th></tr></thead>
<tbody id="tasks"></tbody></table></section>
<section id="detail"><h2 id="title">Select a task</h2>
<div class="muted" id="instruction"></div>
<div class="grid2" style="margin-top:8px">
<div><img id="thumb" alt="camera"><div class="muted" id="thumbcap"></div></div>
<div><h2>Subtask DAG (levels)</h2><div id="dag"></div>
<h2 style="margin-top:10px">Figures</h2><table id="figures"></table></div></div>
<h2 style="margin-top:12px">Two-arm timeline</h2><table class="tl" id="timeline"></table>
<h2 style="margin-top:12px">Stage timings</h2><table id="stages"></table>
<p><a id="reclink" href="#">recording (MCAP, opens in Foxglove Studio)</a></p>
</section></main>
<script>
'use strict';
let selected = new URLSearchParams(location.search).get('task') || '';
const $ = (id) => document.getElementById(id);
const esc = (s) => String(s ?? '').replace(/[&<>"]/g, (c) => ({'&':'&amp;','<':'&lt;','>':'&gt;','"':'&quot;'}[c]));
const short = (s) => String(s || '').replace('TASK_STATUS_', '').replace('ARM_OUTCOME_', '');
async function getJson(url) { const r = await fetch(url); if (!r.ok) throw new Error(url + ': ' + r.status); return r.json(); }
async function refreshTasks() {
  const status = $('status').value;
  const data = await getJson('/api/tasks?limit=100' + (status ? '&status=' + status : ''));
  const filter = $('filter').value.toLowerCase();
  const rows = data.tasks.filter((t) => !filter || t.taskId.toLowerCase().includes(filter) ||
    (t.instruction || '').toLowerCase().includes(filter));
  if (!selected && rows.length) selected = rows[0].taskId;
  $('tasks').innerHTML = rows.map((t) => {
    const m = t.metrics || {};
    return `<tr class="task ${t.taskId === selected ? 'sel' : ''}" data-id="${esc(t.taskId)}"><td>${esc(t.taskId.slice(-10))}</td>` +
      `<td class="st ${short(t.status)}">${short(t.status)}</td><td>${m.rounds || 0}</td>` +
      `<td>${m.rewardAvailable ? Number(m.reward).toFixed(2) : ''}</td><td>${esc(t.instruction)}</td></tr>`;
  }).join('');
  for (const row of document.querySelectorAll('tr.task')) row.onclick = () => { selected = row.dataset.id; refresh(); };
}
function levels(dag) {
  const level = {}; const byId = Object.fromEntries(dag.map((s) => [s.id, s]));
  const of = (id, seen = new Set()) => {
    if (level[id] !== undefined) return level[id];
    if (seen.has(id)) return 1; seen.add(id);
    const preds = (byId[id] && byId[id].predecessors) || [];
    return (level[id] = preds.length ? 1 + Math.max(...preds.map((p) => of(p, seen))) : 1);
  };
  dag.forEach((s) => of(s.id)); return level;
}
async function refreshTask() {
  if (!selected) return;
  const { task, events } = await getJson('/api/task?task_id=' + encodeURIComponent(selected));
  $('title').textContent = 'Task ' + task.taskId + ' \u2014 ' + short(task.status);
  $('instruction').textContent = task.instruction || '';
  const captured = events.filter((e) => e.observationCaptured);
  if (captured.length) {
    const last = captured[captured.length - 1].observationCaptured;
    const src = `/api/thumbnail?task_id=${encodeURIComponent(task.taskId)}&round=${last.round}`;
    if ($('thumb').dataset.src !== src) { $('thumb').src = src; $('thumb').dataset.src = src; }
    $('thumbcap').textContent = `camera after round ${last.round}`;
  }
  const gen = events.filter((e) => e.subtasksGenerated).pop();
  const done = new Set(events.filter((e) => e.subtaskDone).map((e) => e.subtaskDone.subtaskId));
  const failed = new Set(events.filter((e) => e.subtaskFailed).map((e) => e.subtaskFailed.subtaskId));
  if (gen) {
    const dag = gen.subtasksGenerated.dag.subtasks || []; const lv = levels(dag);
    const max = Math.max(1, ...Object.values(lv)); let html = '';
    for (let l = 1; l <= max; ++l) {
      html += `<div class="level"><b>level ${l}</b>` + dag.filter((s) => lv[s.id] === l).map((s) =>
        `<span class="node ${done.has(s.id) ? 'done' : failed.has(s.id) ? 'failed' : ''}" title="${esc(s.text)}">${esc(s.id)}: ${esc(s.text)}</span>`).join('') + '</div>';
    }
    $('dag').innerHTML = html;
  }
  const planned = Object.fromEntries(events.filter((e) => e.roundPlanned).map((e) => [e.roundPlanned.round, e.roundPlanned]));
  const executed = events.filter((e) => e.roundExecuted).map((e) => e.roundExecuted);
  const arms = [...new Set(executed.flatMap((r) => r.arms.map((a) => a.arm)))].sort();
  let tl = '<tr><th></th>' + executed.map((r) => `<th>round ${r.round}</th>`).join('') + '</tr>';
  for (const arm of arms) {
    tl += `<tr><td class="arm">${esc(arm)}</td>` + executed.map((r) => {
      const a = r.arms.find((x) => x.arm === arm) || {}; const o = short(a.outcome);
      return `<td><span class="cell ${o}">${esc(a.subtaskId || 'idle')}${o && o !== 'COMPLETED' && o !== 'IDLE' ? ' ' + o : ''}</span></td>`;
    }).join('') + '</tr>';
  }
  tl += '<tr><td class="arm muted">motion</td>' + executed.map((r) => `<td class="muted">${Number(r.motionTimeS || 0).toFixed(1)} s${planned[r.round] && planned[r.round].singleArmFallback ? ' (one arm)' : ''}</td>`).join('') + '</tr>';
  $('timeline').innerHTML = tl;
  const m = task.metrics || {};
  const stages = m.stageTimes || []; const total = Math.max(1e-9, ...stages.map((s) => s.seconds));
  $('stages').innerHTML = stages.map((s) => `<tr><td style="width:70px">${esc(s.stage)}</td><td style="width:70px">${Number(s.seconds).toFixed(2)} s</td>` +
    `<td><div class="bar" style="width:${(100 * s.seconds / total).toFixed(1)}%"></div></td></tr>`).join('');
  $('figures').innerHTML = [['rounds', `${m.rounds || executed.length} (lower bound ${m.roundsLowerBound || '?'})`],
    ['reward', m.rewardAvailable ? Number(m.reward).toFixed(3) : '\u2014'],
    ['subtasks', `${m.subtasksDone || done.size} / ${m.subtasksTotal || (gen ? gen.subtasksGenerated.dag.subtasks.length : 0)} done, ${m.retries || 0} retries`],
    ['wall time', m.wallTimeS ? Number(m.wallTimeS).toFixed(1) + ' s' : 'running']]
    .map(([k, v]) => `<tr><td>${k}</td><td>${esc(v)}</td></tr>`).join('');
  $('reclink').href = '/recording?task_id=' + encodeURIComponent(task.taskId);
}
async function refresh() {
  $('clock').textContent = new Date().toISOString().slice(0, 19).replace('T', ' ') + ' UTC';
  try { await refreshTasks(); await refreshTask(); } catch (e) { $('clock').textContent += ' \u2014 ' + e.message; }
}
$('status').onchange = refresh; $('filter').oninput = refresh;
refresh(); setInterval(refresh, 2000);
</script></body></html>
)HTML";
}

}  // namespace exs2d::orchestrator::console
