// Opens the report.html of ratsim run folders in headless Chromium and checks what a person
// would see: every image decodes, nothing fails to load, no script error, and the tables hold
// the numbers of the folder's own files (metrics.json, summary.json, timing.json, sweep.json,
// trials.csv), formatted as tools/report/report.cpp formats them.
//
//   node report_browser_test.mjs [--screenshots DIR] [--chromium EXE] RUN_FOLDER [RUN_FOLDER ...]
//   node report_browser_test.mjs --self-test [--chromium EXE] RUN_FOLDER [RUN_FOLDER ...]
//
// Exit 0: no problem; 1: a problem (one line each); 2: bad arguments (e.g. no report.html).
// --self-test builds broken copies of each folder in a temp dir and exits 0 only if the checks
// catch each one (and pass the unbroken copy), so the test shows it can fail.
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const USAGE =
  'usage: node report_browser_test.mjs [--screenshots DIR] [--chromium EXE] RUN_FOLDER [RUN_FOLDER ...]\n' +
  '       node report_browser_test.mjs --self-test [--chromium EXE] RUN_FOLDER [RUN_FOLDER ...]';

// ---- Numbers as report.cpp prints them (fmt 9) ----

// The exact decimal value of a finite double: |x| = digits * 10^exp10 (digits a BigInt).
function exactDecimal(x) {
  const view = new DataView(new ArrayBuffer(8));
  view.setFloat64(0, Math.abs(x));
  const bits = view.getBigUint64(0);
  const biased = Number((bits >> 52n) & 0x7ffn);
  const frac = bits & ((1n << 52n) - 1n);
  const mant = biased === 0 ? frac : frac | (1n << 52n);
  const e2 = (biased === 0 ? 1 : biased) - 1075;
  if (e2 >= 0) return { digits: mant << BigInt(e2), exp10: 0 };
  return { digits: mant * 5n ** BigInt(-e2), exp10: e2 };
}

// round(|x| / 10^pos) with ties to even: fmt rounds the exact value so, where JavaScript's
// toFixed rounds ties up (0.125 -> "0.13", fmt "0.12").
function roundAt(dec, pos) {
  if (dec.exp10 >= pos) return dec.digits * 10n ** BigInt(dec.exp10 - pos);
  const unit = 10n ** BigInt(pos - dec.exp10);
  let q = dec.digits / unit;
  const r = dec.digits % unit;
  const half = unit / 2n;
  if (r > half || (r === half && q % 2n === 1n)) q += 1n;
  return q;
}

const negative = (x) => x < 0 || Object.is(x, -0);

// fmt "{:.Nf}".
function fmtFixed(x, prec) {
  if (!Number.isFinite(x)) return Number.isNaN(x) ? 'nan' : negative(x) ? '-inf' : 'inf';
  let s = roundAt(exactDecimal(x), -prec).toString();
  if (prec > 0) {
    s = s.padStart(prec + 1, '0');
    s = s.slice(0, s.length - prec) + '.' + s.slice(s.length - prec);
  }
  return (negative(x) ? '-' : '') + s;
}

const stripZeros = (s) => (s.includes('.') ? s.replace(/0+$/, '').replace(/\.$/, '') : s);

// fmt "{:.Pg}" (C's %g: no trailing zeros, exponent of at least two digits).
function fmtGeneral(x, P) {
  if (!Number.isFinite(x)) return Number.isNaN(x) ? 'nan' : negative(x) ? '-inf' : 'inf';
  if (x === 0) return negative(x) ? '-0' : '0';
  const dec = exactDecimal(x);
  const e = dec.digits.toString().length - 1 + dec.exp10;
  let n = roundAt(dec, e - P + 1);
  let X = e;
  if (n.toString().length > P) {
    X += 1;
    n /= 10n;
  }
  if (X >= -4 && X < P) return stripZeros(fmtFixed(x, P - 1 - X));
  const d = n.toString();
  const mant = stripZeros(d[0] + '.' + d.slice(1));
  const exp = (X < 0 ? '-' : '+') + String(Math.abs(X)).padStart(2, '0');
  return (negative(x) ? '-' : '') + mant + 'e' + exp;
}

// ---- JSON that keeps what nlohmann::json keeps: integer or float, and where each number is ----

// A number of a JSON file: its value, whether its literal is an integer (nlohmann stores
// "17" as an integer and "17.0" as a double, and report.cpp prints the two differently), and
// its place in the text (the self-test rewrites one).
class JNum {
  constructor(text, start) {
    this.text = text;
    this.value = Number(text);
    this.integer = /^-?\d+$/.test(text);
    this.start = start;
    this.end = start + text.length;
  }
}

function parseJson(text) {
  let i = 0;
  const fail = (what) => {
    throw new Error(`${what} at offset ${i}`);
  };
  const ws = () => {
    while (i < text.length && ' \t\r\n'.includes(text[i])) i++;
  };
  const take = (ch) => {
    ws();
    if (text[i] !== ch) return false;
    i++;
    return true;
  };
  const value = () => {
    if (take('{')) {
      const obj = Object.create(null); // a key "__proto__" is a key like any other
      if (take('}')) return obj;
      do {
        ws();
        if (text[i] !== '"') fail('expected a key');
        const key = string();
        if (!take(':')) fail("expected ':'");
        obj[key] = value();
      } while (take(','));
      if (!take('}')) fail("expected ',' or '}'");
      return obj;
    }
    if (take('[')) {
      const arr = [];
      if (take(']')) return arr;
      do arr.push(value());
      while (take(','));
      if (!take(']')) fail("expected ',' or ']'");
      return arr;
    }
    const c = text[i];
    if (c === '"') return string();
    for (const [word, v] of Object.entries({ true: true, false: false, null: null })) {
      if (text.startsWith(word, i)) {
        i += word.length;
        return v;
      }
    }
    const m = /^-?(0|[1-9]\d*)(\.\d+)?([eE][+-]?\d+)?/.exec(text.slice(i, i + 400));
    if (!m) fail('unexpected character');
    const num = new JNum(m[0], i);
    i += m[0].length;
    return num;
  };
  const string = () => {
    const start = i++;
    while (i < text.length && text[i] !== '"') i += text[i] === '\\' ? 2 : 1;
    if (i >= text.length) fail('unterminated string');
    i++;
    return JSON.parse(text.slice(start, i));
  };
  const v = value();
  ws();
  if (i !== text.length) fail('trailing characters');
  return v;
}

const isObj = (v) => v !== null && typeof v === 'object' && !Array.isArray(v) && !(v instanceof JNum);
const numOf = (v) => (v instanceof JNum ? v.value : typeof v === 'number' ? v : null);
function at(j, keys) {
  let p = j;
  for (const k of keys) {
    if (!isObj(p) || !(k in p)) return null;
    p = p[k];
  }
  return p;
}

// report.cpp ValueText: null/NaN "n/a", integers as such, doubles with 4 significant digits.
// undefined: a value the port does not cover (objects inside arrays, printed as JSON).
function valueText(v) {
  if (v === null) return 'n/a';
  if (typeof v === 'boolean') return v ? 'yes' : 'no';
  if (v instanceof JNum) {
    if (v.integer) return BigInt(v.text).toString();
    return Number.isFinite(v.value) ? fmtGeneral(v.value, 4) : 'n/a';
  }
  if (typeof v === 'number') return Number.isFinite(v) ? fmtGeneral(v, 4) : 'n/a';
  if (typeof v === 'string') {
    const bytes = Buffer.byteLength(v, 'utf8');
    return bytes > 120 ? `(${bytes} characters)` : v;
  }
  if (Array.isArray(v)) {
    const parts = v.map(valueText);
    return parts.includes(undefined) ? undefined : parts.join(', ');
  }
  return undefined;
}
const finite = (v) => numOf(v) !== null && Number.isFinite(numOf(v));
const pct = (v) => (finite(v) ? `${fmtFixed(100 * numOf(v), 1)} %` : 'n/a');
const metres = (v) => (finite(v) ? `${fmtFixed(numOf(v), 2)} m` : 'n/a');
// A JSON value as the failure message shows it.
const raw = (v) => (v instanceof JNum ? v.text : v === undefined ? '(absent)' : JSON.stringify(v));

function flatten(j, prefix, rows) {
  for (const [k, v] of Object.entries(j)) {
    const key = prefix ? `${prefix}.${k}` : k;
    if (isObj(v)) flatten(v, key, rows);
    else rows.push([key, v]);
  }
}

// ---- What the page should show, from the folder's files (mirrors report.cpp) ----

const METRIC_SECTIONS = [
  ['precision_recall', 'Precision-recall (Milford & Wyeth 2010, section 6)'],
  ['error_recall', 'Error-recall and template area (Milford et al. 2011)'],
  ['loop_closure', 'Loop closure'],
  ['coverage', 'Coverage (lost frames counted as misses)'],
  ['map', 'Map accuracy'],
  ['config', 'Evaluation settings'],
];

// Tables of a run page: [{title, h2, source, rows: [[label, expected text, value, its name, source]]}]
// or {title, h2, source, grid: [objects]} for a summary array shown as a grid.
function runTables(files) {
  const tables = [];
  const m = files.metrics;
  if (isObj(m)) {
    // The headline rows: label, how report.cpp formats the value, where metrics.json holds it.
    const row = (label, format, keys) => [label, format(at(m, keys)), at(m, keys), keys.join('.')];
    const er = (k) => at(m, ['error_recall', k]);
    // report.cpp's recall tolerance: metrics.json, else summary.json, else 5 m.
    const tol = finite(at(m, ['config', 'er_distance_m']))
      ? [at(m, ['config', 'er_distance_m']), 'config.er_distance_m', 'metrics.json']
      : finite(at(files.summary, ['evaluation', 'tolerance_m']))
        ? [at(files.summary, ['evaluation', 'tolerance_m']), 'evaluation.tolerance_m', 'summary.json']
        : [5, '(default)', 'report.cpp'];
    tables.push({
      title: 'Results',
      h2: null,
      source: 'metrics.json',
      rows: [
        row('precision (Milford & Wyeth 2010 rule)', pct, ['precision_recall', 'precision']),
        row('recall (Milford & Wyeth 2010 rule)', pct, ['precision_recall', 'recall']),
        row('recall over all frames (lost revisits as misses)', pct, ['coverage', 'recall_all_frames']),
        [
          'precision / recall (Milford et al. 2011 rule)',
          `${pct(er('precision'))} / ${pct(er('recall'))}`,
          `${raw(er('precision'))} / ${raw(er('recall'))}`,
          'error_recall.precision / recall',
        ],
        row('mean recall error', metres, ['error_recall', 'mean_error_m']),
        row('mean template radius', metres, ['error_recall', 'mean_template_radius_m']),
        row('loop-closure recall', pct, ['loop_closure', 'recall']),
        row('loop-closure recall over all frames', pct, ['coverage', 'loop_closure_recall_all_frames']),
        [
          'frames delivered / lost',
          `${valueText(at(m, ['coverage', 'frames_delivered']))} / ${valueText(at(m, ['coverage', 'frames_lost']))}`,
          `${raw(at(m, ['coverage', 'frames_delivered']))} / ${raw(at(m, ['coverage', 'frames_lost']))}`,
          'coverage.frames_delivered / frames_lost',
        ],
        row('map error after alignment (RMS)', metres, ['map', 'rms_error_m']),
        row('correct links', pct, ['map', 'link_correct_share']),
        ['recall tolerance', `${fmtGeneral(numOf(tol[0]), 6)} m`, ...tol],
      ],
    });
    for (const [key, title] of METRIC_SECTIONS) {
      if (!isObj(m[key])) continue;
      const rows = [];
      flatten(m[key], '', rows);
      tables.push({
        title,
        h2: 'Metrics',
        source: 'metrics.json',
        rows: rows.map(([k, v]) => [k, valueText(v), v, `${key}.${k}`]),
      });
    }
    const rest = [];
    for (const [k, v] of Object.entries(m)) {
      if (METRIC_SECTIONS.some(([s]) => s === k)) continue;
      if (isObj(v)) flatten(v, k, rest);
      else rest.push([k, v]);
    }
    if (rest.length) {
      tables.push({
        title: 'Other',
        h2: 'Metrics',
        source: 'metrics.json',
        rows: rest.map(([k, v]) => [k, valueText(v), v, k]),
      });
    }
  }
  const s = files.summary;
  if (isObj(s)) {
    const COUNTS = [
      'frames',
      'corrupted_frames',
      'templates_learnt',
      'frames_recalled',
      'templates',
      'experiences',
      'links',
      'frames_simulated',
      'frames_dropped',
      'simulated_s',
    ];
    const setup = [],
      counts = [];
    for (const [k, v] of Object.entries(s)) {
      if (k === 'text' || k === 'command' || k === 'evaluation' || isObj(v)) continue;
      if (Array.isArray(v) && v.length && isObj(v[0])) {
        tables.push({ title: k, h2: null, source: 'summary.json', grid: v });
        continue;
      }
      (COUNTS.includes(k) ? counts : setup).push([k, valueText(v), v, k]);
    }
    if (isObj(files.timing)) {
      for (const k of ['frames_per_s', 'elapsed_s']) {
        if (k in files.timing)
          counts.push([k, valueText(files.timing[k]), files.timing[k], k, 'timing.json']);
      }
    }
    if (setup.length) tables.push({ title: 'Setup', h2: null, source: 'summary.json', rows: setup });
    if (counts.length) tables.push({ title: 'Counts', h2: null, source: 'summary.json', rows: counts });
  }
  return tables;
}

// A minimal CSV reader for trials.csv (quotes allowed).
function readCsv(text) {
  const lines = text
    .split('\n')
    .map((l) => l.replace(/\r$/, ''))
    .filter((l) => l.length);
  const split = (line) => {
    const out = [];
    let cur = '';
    let quoted = false;
    for (let i = 0; i < line.length; i++) {
      const c = line[i];
      if (quoted) {
        if (c === '"' && line[i + 1] === '"') {
          cur += '"';
          i++;
        } else if (c === '"') quoted = false;
        else cur += c;
      } else if (c === '"') quoted = true;
      else if (c === ',') {
        out.push(cur);
        cur = '';
      } else cur += c;
    }
    out.push(cur);
    return out;
  };
  const header = split(lines[0] ?? '');
  return lines.slice(1).map((l) => Object.fromEntries(split(l).map((v, i) => [header[i], v])));
}
const csvNumber = (t) => (t === '' || t === 'nan' || t === 'NaN' ? NaN : Number(t));

// ---- The page ----

// Every table with the h2 it stands under and the h3 right before it, cells as text.
function pageTables() {
  const out = [];
  let h2 = null;
  for (const el of document.querySelectorAll('h2, table')) {
    if (el.tagName === 'H2') {
      h2 = el.textContent.trim();
      continue;
    }
    const prev = el.previousElementSibling;
    out.push({
      h2,
      h3: prev && prev.tagName === 'H3' ? prev.textContent.trim() : null,
      rows: [...el.rows].map((r) =>
        [...r.cells].map((c) => ({ th: c.tagName === 'TH', text: c.textContent })),
      ),
      summary: el.closest('details')?.querySelector('summary')?.textContent ?? null,
    });
  }
  return {
    tables: out,
    h2s: [...document.querySelectorAll('h2')].map((h) => h.textContent.trim()),
    notes: [...document.querySelectorAll('p.note')].map((p) => p.textContent),
  };
}

// Waits for each image, decodes it and reports its size.
async function pageImages() {
  const imgs = [...document.images];
  return Promise.all(
    imgs.map(async (img, index) => {
      if (!img.complete) {
        await new Promise((done) => {
          img.addEventListener('load', done, { once: true });
          img.addEventListener('error', done, { once: true });
        });
      }
      let decodeError = null;
      try {
        await img.decode();
      } catch (e) {
        decodeError = String(e && e.message ? e.message : e);
      }
      return {
        index,
        alt: img.alt,
        src: img.getAttribute('src')?.slice(0, 48) ?? '',
        complete: img.complete,
        width: img.naturalWidth,
        height: img.naturalHeight,
        decodeError,
      };
    }),
  );
}

function compareKv(problems, table, page, stats) {
  const where = table.h2 ? `${table.h2} / ${table.title}` : table.title;
  const pt = page.tables.find((t) => t.h3 === table.title && t.h2 === table.h2);
  if (!pt) {
    problems.push(
      `table "${where}" is not in the page (${table.source} has ${table.rows.length} values for it)`,
    );
    return;
  }
  const shown = new Map();
  for (const r of pt.rows) {
    const key = r[0]?.text ?? '';
    if (shown.has(key)) problems.push(`${where}: row "${key}" appears twice`);
    shown.set(key, r[1]?.text);
  }
  for (const [label, expected, value, name, source = table.source] of table.rows) {
    if (!shown.has(label)) {
      problems.push(`${where}: "${label}" missing from the page (${source} ${name} = ${raw(value)})`);
      continue;
    }
    const got = shown.get(label);
    shown.delete(label);
    if (expected === undefined) continue; // a value the port does not format; its row is there
    stats.values++;
    if (got !== expected) {
      problems.push(
        `${where}: "${label}" shows "${got}" but ${source} ${name} = ${raw(value)} (expected "${expected}")`,
      );
    }
  }
  for (const label of shown.keys())
    problems.push(`${where}: "${label}" is in the page but not in ${table.source}`);
}

function compareGrid(problems, table, page, stats) {
  const pt = page.tables.find((t) => t.h3 === table.title && t.h2 === table.h2);
  if (!pt) {
    problems.push(
      `table "${table.title}" is not in the page (${table.source} ${table.title} has ${table.grid.length} rows)`,
    );
    return;
  }
  const keys = [];
  for (const r of table.grid)
    if (isObj(r)) for (const k of Object.keys(r)) if (!keys.includes(k)) keys.push(k);
  const header = (pt.rows[0] ?? []).map((c) => c.text);
  for (const k of keys)
    if (!header.includes(k)) problems.push(`${table.title}: column "${k}" missing from the page`);
  for (const h of header)
    if (!keys.includes(h))
      problems.push(`${table.title}: column "${h}" is in the page but not in ${table.source}`);
  const body = pt.rows.slice(1);
  if (body.length !== table.grid.length) {
    problems.push(`${table.title}: ${body.length} rows in the page, ${table.grid.length} in ${table.source}`);
  }
  table.grid.forEach((r, i) => {
    if (!body[i]) return;
    for (const k of keys) {
      const col = header.indexOf(k);
      if (col < 0) continue;
      const v = isObj(r) && k in r ? r[k] : undefined;
      const expected = v === undefined ? '' : valueText(v);
      if (expected === undefined) continue;
      stats.values++;
      const got = body[i][col]?.text;
      if (got !== expected) {
        problems.push(
          `${table.title} row ${i + 1}: ${k} shows "${got}" but ${table.source} holds ${raw(v)} (expected "${expected}")`,
        );
      }
    }
  });
}

// The Sweep section (report.cpp SweepHtmlSection) against sweep.json and trials.csv.
function compareSweep(problems, files, page, stats) {
  if (!page.h2s.includes('Sweep')) {
    problems.push('the folder has trials.csv but the page has no Sweep section');
    return;
  }
  const trials = files.trials;
  const tables = page.tables.filter((t) => t.h2 === 'Sweep');
  const headerOf = (t) => (t.rows[0] ?? []).map((c) => c.text);
  const groupsTable = tables.find((t) => headerOf(t)[0] === 'group');
  const trialsTable = tables.find((t) => headerOf(t)[0] === 'label');
  const sweep = files.sweep;
  if (!groupsTable) problems.push('Sweep: the table of groups is not in the page');
  else if (isObj(sweep) && isObj(sweep.groups)) {
    const header = headerOf(groupsTable);
    // The page's "best recall" column uses the floor its header names; compare it when that is
    // sweep.json's min_precision.
    const floorText = /precision >= ([\d.]+) %/.exec(header[4] ?? '');
    const floor = floorText ? Number(floorText[1]) / 100 : NaN;
    const sweepFloor = numOf(sweep.min_precision);
    const compareBest = floor === sweepFloor;
    if (!compareBest) {
      console.log(
        `  note: the page's best recall is at precision >= ${floorText?.[1]} %, sweep.json's at ${raw(sweep.min_precision)}: not compared`,
      );
    }
    const rows = new Map();
    for (const r of groupsTable.rows.slice(1))
      rows.set(
        r[0].text === '' ? 'all' : r[0].text,
        r.map((c) => c.text),
      ); // sweep.json names the unnamed group "all"
    for (const [name, g] of Object.entries(sweep.groups)) {
      const r = rows.get(name);
      rows.delete(name);
      if (!r) {
        problems.push(`Sweep: group "${name}" of sweep.json missing from the page`);
        continue;
      }
      const n = trials.filter((t) => (t.group === '' ? 'all' : t.group) === name).length;
      const checks = [
        ['trials', String(n), `trials.csv has ${n} rows`],
        ['PR area', valueText(g.pr_auc), `sweep.json pr_auc = ${raw(g.pr_auc)}`],
        [
          'recall range',
          `${valueText(g.recall_min)} to ${valueText(g.recall_max)}`,
          `sweep.json recall_min, recall_max = ${raw(g.recall_min)}, ${raw(g.recall_max)}`,
        ],
      ];
      if (compareBest) {
        checks.push([
          'best recall',
          g.found === true ? `${pct(g.recall_at_precision)} (${g.best_label})` : 'none',
          `sweep.json recall_at_precision = ${raw(g.recall_at_precision)} (${g.best_label ?? 'none found'})`,
        ]);
      }
      checks.forEach(([what, expected, source], k) => {
        stats.values++;
        if (r[k + 1] !== expected)
          problems.push(
            `Sweep group "${name}": ${what} shows "${r[k + 1]}" but ${source} (expected "${expected}")`,
          );
      });
    }
    for (const name of rows.keys())
      problems.push(`Sweep: group "${name}" is in the page but not in sweep.json`);
  } else {
    problems.push('Sweep: no sweep.json (or no groups in it) to check the table of groups against');
  }
  if (!trialsTable) {
    problems.push('Sweep: the table of trials is not in the page');
    return;
  }
  const body = trialsTable.rows.slice(1);
  if (body.length !== trials.length)
    problems.push(`Sweep: ${body.length} trials in the page, ${trials.length} rows in trials.csv`);
  const summaryCount = /trials \((\d+)\)/.exec(trialsTable.summary ?? '');
  if (isObj(sweep)) {
    const expected = (numOf(sweep.trials) ?? 0) - (numOf(sweep.missing) ?? 0);
    stats.values++;
    if (!summaryCount || Number(summaryCount[1]) !== expected) {
      problems.push(
        `Sweep: the page says "${trialsTable.summary}" but sweep.json has ${expected} complete trials`,
      );
    }
  }
  // recall_all_frames: sweeps written before it have no such column (report.cpp shows n/a).
  const cols = ['label', 'group', 'td', 'precision', 'recall', 'recall_all_frames', 'mean_error_m',
    'template_radius_m'];
  trials.forEach((t, i) => {
    if (!body[i]) return;
    cols.forEach((c, k) => {
      const expected = k < 2 ? (t[c] ?? '') : valueText(csvNumber(t[c] ?? ''));
      stats.values++;
      const got = body[i][k]?.text;
      if (got !== expected)
        problems.push(
          `Sweep trial ${i + 1}: ${c} shows "${got}" but trials.csv holds "${t[c]}" (expected "${expected}")`,
        );
    });
  });
}

// ---- One folder ----

function readFolder(folder, problems) {
  const files = {};
  const json = (name) => {
    const f = path.join(folder, name);
    if (!fs.existsSync(f)) return undefined;
    try {
      return parseJson(fs.readFileSync(f, 'utf8'));
    } catch (e) {
      problems.push(`${name}: malformed JSON: ${e.message}`);
      return undefined;
    }
  };
  files.metrics = json('metrics.json');
  files.summary = json('summary.json');
  files.timing = json('timing.json');
  files.sweep = json('sweep.json');
  const trials = path.join(folder, 'trials.csv');
  files.trials = fs.existsSync(trials) ? readCsv(fs.readFileSync(trials, 'utf8')) : null;
  files.frames = fs.existsSync(path.join(folder, 'frames.csv'));
  return files;
}

// Checks one folder; returns its problems (strings).
async function checkFolder(browser, folder, screenshotDir, quietSummary = false) {
  const problems = [];
  const name = path.basename(path.resolve(folder));
  const report = path.resolve(folder, 'report.html');
  const url = pathToFileURL(report).href;
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
  // Nothing leaves the machine: the report is self-contained, any network request is a problem.
  const aborted = new Set();
  await context.route(/^(https?|wss?|ftp):/, (route) => {
    aborted.add(route.request().url());
    return route.abort();
  });
  const page = await context.newPage();
  page.on('console', (msg) => {
    if (msg.type() === 'error') problems.push(`console error: ${msg.text().split('\n')[0]}`);
  });
  page.on('pageerror', (err) => problems.push(`page error: ${String(err.message ?? err).split('\n')[0]}`));
  page.on('request', (req) => {
    const u = req.url();
    if (u !== url && !u.startsWith('data:'))
      problems.push(`the page loads ${u.slice(0, 120)}: a report must be self-contained`);
  });
  page.on('requestfailed', (req) => {
    if (aborted.has(req.url())) return;
    problems.push(
      `request failed: ${req.url().slice(0, 120)} (${req.failure()?.errorText ?? 'unknown error'})`,
    );
  });
  page.on('response', (res) => {
    if (res.status() >= 400) problems.push(`response ${res.status()} for ${res.url().slice(0, 120)}`);
  });

  const files = readFolder(folder, problems);
  let images = [];
  const stats = { values: 0 };
  try {
    const res = await page.goto(url, { waitUntil: 'load', timeout: 60000 });
    if (res && res.status() >= 400) problems.push(`report.html answered ${res.status()}`);
    images = await page.evaluate(pageImages);
    for (const im of images) {
      const what = `image ${im.index + 1} (alt "${im.alt}", src ${im.src}...)`;
      if (im.decodeError) problems.push(`${what} does not decode: ${im.decodeError}`);
      else if (!im.complete || im.width <= 0 || im.height <= 0)
        problems.push(`${what} did not load (${im.width}x${im.height})`);
    }
    const pageData = await page.evaluate(pageTables);
    for (const t of runTables(files)) {
      if (t.grid) compareGrid(problems, t, pageData, stats);
      else compareKv(problems, t, pageData, stats);
    }
    if (
      files.frames &&
      !isObj(files.metrics) &&
      !pageData.notes.some((n) => n.startsWith('No metrics.json'))
    ) {
      problems.push('no metrics.json in the folder, and the page does not say so');
    }
    if (files.trials) compareSweep(problems, files, pageData, stats);
    else if (files.sweep)
      problems.push('sweep.json without trials.csv: the report has nothing to render the sweep from');
    if (screenshotDir) {
      fs.mkdirSync(screenshotDir, { recursive: true });
      await page.screenshot({ path: path.join(screenshotDir, `${name}.png`), fullPage: true });
    }
  } catch (e) {
    problems.push(`browser: ${String(e.message ?? e).split('\n')[0]}`);
  } finally {
    await context.close();
  }
  if (!quietSummary) {
    const state = problems.length
      ? `FAIL (${problems.length} problem${problems.length > 1 ? 's' : ''})`
      : 'ok';
    for (const p of problems) console.log(`${name}: ${p}`);
    console.log(
      `${state} ${name}: ${images.length} images decoded and sized, ${stats.values} values compared with the folder's files` +
        (screenshotDir ? `, screenshot ${path.join(screenshotDir, name + '.png')}` : ''),
    );
  }
  return problems;
}

// ---- Self-test: broken copies of a folder must fail ----

const FMT_CASES = [
  // fmt 9 output for these doubles: {:.2f} | {:.1f} | {:.4g} | {:g}
  [0.125, '0.12', '0.1', '0.125', '0.125'],
  [0.375, '0.38', '0.4', '0.375', '0.375'],
  [0.25, '0.25', '0.2', '0.25', '0.25'],
  [0.015625, '0.02', '0.0', '0.01562', '0.015625'],
  [1.0625, '1.06', '1.1', '1.062', '1.0625'],
  [12345, '12345.00', '12345.0', '1.234e+04', '12345'],
  [1e-5, '0.00', '0.0', '1e-05', '1e-05'],
  [0.00012345, '0.00', '0.0', '0.0001234', '0.00012345'],
  [123456789, '123456789.00', '123456789.0', '1.235e+08', '1.23457e+08'],
  [9.9995, '10.00', '10.0', '9.999', '9.9995'],
  [99995, '99995.00', '99995.0', '1e+05', '99995'],
  [-0, '-0.00', '-0.0', '-0', '-0'],
  [1e21, '1000000000000000000000.00', '1000000000000000000000.0', '1e+21', '1e+21'],
];

function formatterProblems() {
  const out = [];
  for (const [x, f2, f1, g4, g6] of FMT_CASES) {
    const got = [fmtFixed(x, 2), fmtFixed(x, 1), fmtGeneral(x, 4), fmtGeneral(x, 6)];
    [f2, f1, g4, g6].forEach((want, k) => {
      if (got[k] !== want) out.push(`formatting ${x}: "${got[k]}", fmt gives "${want}"`);
    });
  }
  return out;
}

// The first base64 image's first bytes overwritten: no longer a PNG/JPEG.
function breakImage(html) {
  const m = /src="data:image\/[a-z]+;base64,/.exec(html);
  if (!m) return null;
  const at = m.index + m[0].length;
  return html.slice(0, at) + 'A'.repeat(16) + html.slice(at + 16);
}
const inject = (html, snippet) =>
  html.includes('</body>') ? html.replace('</body>', `${snippet}\n</body>`) : null;

// Numbers of the folder's files changed so that the page's rounding shows it: a precision, an
// experience count (metrics.json and summary.json), a sweep's recall range.
function changedNumbers(folder) {
  const candidates = [
    ['metrics.json', ['precision_recall', 'precision']],
    ['metrics.json', ['map', 'experiences']],
    ['summary.json', ['experiences']],
    ['sweep.json', ['groups', null, 'recall_max']],
  ];
  const out = [];
  for (const [file, keys] of candidates) {
    const f = path.join(folder, file);
    if (!fs.existsSync(f)) continue;
    const text = fs.readFileSync(f, 'utf8');
    let j = parseJson(text);
    for (const k of keys) j = isObj(j) ? j[k ?? Object.keys(j)[0]] : null;
    if (!(j instanceof JNum)) continue;
    const v = j.integer ? String(j.value + 7) : String(j.value > 0.5 ? j.value - 0.123 : j.value + 0.123);
    out.push({
      file,
      name: keys.filter(Boolean).join('.'),
      text: text.slice(0, j.start) + v + text.slice(j.end),
      from: j.text,
      to: v,
    });
  }
  return out;
}

async function selfTest(browser, folder) {
  const failures = formatterProblems();
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'report-self-test-'));
  const html = fs.readFileSync(path.join(folder, 'report.html'), 'utf8');
  // Copy the files the checks read; the page itself must not need the rest (self-contained).
  const copy = (sub, changes = {}) => {
    const dir = path.join(tmp, sub);
    fs.mkdirSync(dir);
    for (const f of [
      'report.html',
      'metrics.json',
      'summary.json',
      'timing.json',
      'sweep.json',
      'trials.csv',
      'frames.csv',
    ]) {
      if (f in changes) fs.writeFileSync(path.join(dir, f), changes[f]);
      else if (fs.existsSync(path.join(folder, f))) fs.copyFileSync(path.join(folder, f), path.join(dir, f));
    }
    return dir;
  };
  const cases = [
    ['unchanged copy', {}, null],
    ['an image with corrupted bytes', { 'report.html': breakImage(html) }, /does not decode|did not load/],
    [
      'a missing image file',
      { 'report.html': inject(html, '<img src="missing.png" alt="missing">') },
      /request failed: .*missing\.png/,
    ],
    [
      'console.error',
      { 'report.html': inject(html, "<script>console.error('x')</script>") },
      /^console error: x$/,
    ],
    [
      'an uncaught exception',
      { 'report.html': inject(html, "<script>throw new Error('boom')</script>") },
      /^page error: .*boom/,
    ],
    [
      'a row removed from a table',
      { 'report.html': html.replace(/<tr>(<th>[^<]*<\/th>)?<td>.*?<\/tr>\n/, '') },
      /missing from the page/,
    ],
    ...changedNumbers(folder).map((n) => [
      `${n.file} ${n.name} changed from ${n.from} to ${n.to}`,
      { [n.file]: n.text },
      new RegExp(`shows .* but ${n.file.replace('.', '\\.')}`),
    ]),
  ];
  for (const [k, [what, changes, expect]] of cases.entries()) {
    if (Object.values(changes).some((v) => v === null)) {
      failures.push(`self-test "${what}": the report has nothing to break that way`);
      continue;
    }
    const problems = await checkFolder(browser, copy(`case${k}`, changes), null, true);
    if (!expect && problems.length)
      failures.push(`self-test "${what}": expected to pass, got: ${problems[0]}`);
    else if (expect && !problems.some((p) => expect.test(p))) {
      failures.push(
        `self-test "${what}": not caught (${problems.length ? 'got: ' + problems[0] : 'no problem reported'})`,
      );
    } else {
      console.log(
        `self-test ${expect ? 'caught' : 'passed'} ${what}${expect ? ': ' + problems.find((p) => expect.test(p)) : ''}`,
      );
    }
  }
  fs.rmSync(tmp, { recursive: true, force: true });
  for (const f of failures) console.log(f);
  console.log(
    `${failures.length ? 'FAIL' : 'ok'} self-test on ${path.basename(path.resolve(folder))}: ${cases.length} cases, ` +
      `${FMT_CASES.length} formatting cases, ${failures.length} failures`,
  );
  return failures.length === 0;
}

// ---- Main ----

function parseArgs(argv) {
  const opts = { screenshots: null, chromium: '/usr/bin/chromium', selfTest: false, folders: [] };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--screenshots' || a === '--chromium') {
      if (i + 1 >= argv.length) throw new Error(`${a} needs a value`);
      opts[a.slice(2)] = argv[++i];
    } else if (a === '--self-test') opts.selfTest = true;
    else if (a === '-h' || a === '--help') {
      console.log(USAGE);
      process.exit(0);
    } else if (a.startsWith('-')) throw new Error(`unknown option ${a}`);
    else opts.folders.push(a);
  }
  if (!opts.folders.length) throw new Error('no run folder given');
  for (const f of opts.folders) {
    if (!fs.existsSync(path.join(f, 'report.html'))) throw new Error(`${f}: no report.html`);
  }
  if (!fs.existsSync(opts.chromium)) throw new Error(`${opts.chromium}: no such browser`);
  return opts;
}

async function main() {
  let opts;
  try {
    opts = parseArgs(process.argv.slice(2));
  } catch (e) {
    console.error(`report_browser_test: ${e.message}\n${USAGE}`);
    return 2;
  }
  const browser = await chromium.launch({ executablePath: opts.chromium, args: ['--no-sandbox'] });
  try {
    if (opts.selfTest) {
      let ok = true;
      for (const f of opts.folders) ok = (await selfTest(browser, f)) && ok;
      return ok ? 0 : 1;
    }
    let bad = 0;
    for (const f of opts.folders) if ((await checkFolder(browser, f, opts.screenshots)).length) bad++;
    console.log(`${opts.folders.length - bad} of ${opts.folders.length} reports passed`);
    return bad ? 1 : 0;
  } finally {
    await browser.close();
  }
}

process.exitCode = await main();
