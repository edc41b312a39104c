"""Writes reports/performance/README.md (to stdout) from the figures bench/compare-peers.sh left
in its data folder: the dam break side by side with the peers, thread scaling, cost against
particle count, the paper-resolution cell and the default harness simulate.

Each figure is the median over the repeats of a run's median ms per step; each ratio is taken
within one repeat (the same minutes of the same machine) and then the median of those is shown.
"""
import glob
import json
import os
import re
import statistics
import sys

data = sys.argv[1]


def load(pattern):
    out = {}
    for f in sorted(glob.glob(os.path.join(data, pattern))):
        m = re.search(r'_t(\d+)(?:_r(\d+))?\.json$', f)
        try:
            out[(os.path.basename(f), int(m.group(1)), int(m.group(2) or 0))] = json.load(open(f))
        except (ValueError, OSError):
            pass
    return out


def ms(d):
    return 1e3 * d.get('s_per_step_median', d['s_per_step'])


def med(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def fmt(x, spec='.1f'):
    return '-' if x is None else format(x, spec)


machine = json.load(open(os.path.join(data, 'machine.json')))
codes = [
    ('cellsph', 'cellsph (f64, kick-drift-kick, Verlet lists)', 'dam_cellsph'),
    ('splash-akinci', 'SPlisHSPlasH 2.19.0 WCSPH, Akinci boundary particles (f32, AVX2)', 'dam_splash-akinci'),
    ('splash-volmap', 'SPlisHSPlasH 2.19.0 WCSPH, volume-map boundary (f32, AVX2)', 'dam_splash-volmap'),
    ('pysph', 'PySPH 1.0b2 WCSPH, EPEC, OpenMP', 'dam_pysph'),
]
runs = {key: load(prefix + '_n*_t*_r*.json') for key, _, prefix in codes}
reps = sorted({r for v in runs.values() for (_, _, r) in v})
n_side = next((d['nside'] for d in runs['cellsph'].values()), None)


def per_rep(key, th):
    return {r: d for (_, t, r), d in runs[key].items() if t == th}


print('# Performance: cellsph against PySPH and SPlisHSPlasH\n')
print('Written by `bench/performance_report.py` from the figures `bench/compare-peers.sh` measured '
      '(in `data/`). Regenerate with `bash bench/compare-peers.sh`.\n')
print('**Machine:** %s, %s cores, %s, %s; %s; cellsph %s; measured %s.\n' % (
    machine['cpu'], machine['cores'], machine['memory'], machine['kernel'], machine['rustc'],
    machine['cellsph_rev'], machine['date']))
print('Each ms/step is the median over %d repeats of a run\'s median step time; a ratio is taken '
      'within one repeat (peers and cellsph run back to back) and the median of the ratios is '
      'shown. This machine is shared and noisy: compare ratios, not absolute times across '
      'reports.\n' % len(reps))

print('## The dam break, n = %s (%s fluid particles), side by side\n' % (
    n_side, fmt(next((d['n_fluid'] for d in runs['cellsph'].values()), None), 'd')))
print('The peers\' case (`../shared/bench/peers/README.md`): cubic spline with support 2dx, '
      'WCSPH, fixed dt = 0.25 h / (1.1 c0), 150 timed steps (PySPH 70) after 10 untimed. cellsph '
      'evaluates 2 neighbour passes a step (density; pressure + viscosity) and the wall-fluid '
      'repulsion on the few fluid-boundary pairs; SPlisHSPlasH WCSPH 3 (density, viscosity, '
      'pressure) and a neighbour search every step; PySPH 2 right-hand-side evaluations a '
      'step (EPEC).\n')
print('| code | threads | ms/step | fluid particle-steps/s | neighbours f-f + f-b | cellsph faster by |')
print('|---|---:|---:|---:|---|---:|')
for key, label, _ in codes:
    for th in (1, 2):
        mine, cs = per_rep(key, th), per_rep('cellsph', th)
        if not mine:
            continue
        t = med([ms(d) for d in mine.values()])
        d0 = next(iter(mine.values()))
        nff = d0.get('nbrs_fluid_fluid_excl_self', d0.get('nbrs_fluid_fluid_incl_self', 1.0) - 1.0)
        nfb = d0.get('nbrs_fluid_boundary', 0.0)
        ratio = med([ms(mine[r]) / ms(cs[r]) for r in mine if r in cs])
        print('| %s | %d | %s | %s | %.1f + %.1f | %s |' % (
            label, th, fmt(t, '.2f'), fmt(d0['n_fluid'] / (t / 1e3), '.3g'), nff, nfb,
            '1 (reference)' if key == 'cellsph' else fmt(ratio, '.2f') + 'x'))
print()
print('**Threads, 1 to 2** (median over repeats of the ratio of one repeat\'s step times; beside it '
      'the ratio of the best 1-thread to the best 2-thread step time over the repeats, the estimator '
      'least disturbed by other tenants of a shared machine):\n')
print('| code | speed-up 1 -> 2 threads (median of ratios) | best over best |')
print('|---|---:|---:|')
for key, label, _ in codes:
    one, two = per_rep(key, 1), per_rep(key, 2)
    s = med([ms(one[r]) / ms(two[r]) for r in one if r in two])
    if s is not None:
        best = min(ms(d) for d in one.values()) / min(ms(d) for d in two.values())
        print('| %s | %.2fx | %.2fx |' % (label, s, best))
print()

inter = load('interleaved_dam_n*_t*_r*.json')
inter_cell = load('interleaved_cell_c*_t*.json')
if inter:
    print('**Threads, 1 to 2, interleaved** (`harness bench --scaling`): one scene stepped in 10 pairs '
          'of adjacent blocks, one block on a 1-thread pool and one on a 2-thread pool (ABBA order), '
          'every step timed; the speed-up is the ratio of the two median step times. Two thread '
          'counts timed milliseconds apart see the same load from other tenants, where separate '
          'runs seconds apart do not (and a 2-thread step waits for the slower of two cores, so a '
          'busy host biases their ratio low). The dam break over the repeats; the cell once each.\n')
    print('| scene | repeats | ms/step 1 thread | ms/step 2 threads | speed-up (median over repeats) | least - largest |')
    print('|---|---:|---:|---:|---:|---|')
    sp = [d['speedup'] for d in inter.values()]
    print('| dam break, n = %s | %d | %.2f | %.2f | %.2fx | %.2f - %.2f |' % (
        n_side, len(sp), med([d['ms_per_step_median_1_thread'] for d in inter.values()]),
        med([d['ms_per_step_median_threads'] for d in inter.values()]), med(sp), min(sp), max(sp)))
    for _, d in sorted(inter_cell.items(), key=lambda kv: kv[1]['n_wall']):
        print('| cell, %d wall + %d fluid | 1 | %.3f | %.3f | %.2fx | |' % (
            d['n_wall'], d['n_fluid'], d['ms_per_step_median_1_thread'],
            d['ms_per_step_median_threads'], d['speedup']))
    print()

phases = load('phases_dam_n*_t*.json')
for _, d in phases.items():
    prof = d.get('profile_median_ms_per_step') or {}
    print('**Where the dam break\'s speed-up goes** (`harness bench dam-break --scaling --profile`, '
          'one more interleaved run with every phase of every step timed): each phase\'s median '
          'time a step on the 1-thread and the 2-thread pool. A phase that did not run in a step '
          'counts 0 there, so the list rebuilds (every few dozen steps) have median 0, as they '
          'have no weight in the median step. Each phase\'s times have a tail to the right (steps '
          'slowed by other tenants), so the sum of the phase medians is below the median step.\n')
    print('| phase | ms 1 thread | ms 2 threads | speed-up |')
    print('|---|---:|---:|---:|')
    rows = sorted(prof.items(), key=lambda kv: -kv[1]['ms_1_thread'])
    for name, p in rows:
        if p['ms_1_thread'] > 0:
            print('| %s | %.3f | %.3f | %s |' % (
                name, p['ms_1_thread'], p['ms_threads'],
                '-' if p['speedup'] is None else '%.2fx' % p['speedup']))
    s1 = sum(p['ms_1_thread'] for p in prof.values())
    s2 = sum(p['ms_threads'] for p in prof.values())
    if s2 > 0:
        print('| sum of the phase medians | %.3f | %.3f | %.2fx |' % (s1, s2, s1 / s2))
    print('| median step | %.3f | %.3f | %.2fx |' % (
        d['ms_per_step_median_1_thread'], d['ms_per_step_median_threads'], d['speedup']))
    print()

scale = load('scale_n*_t*_r*.json')
if scale:
    print('## Cost against particle count (cellsph dam break)\n')
    print('ns per fluid particle-step; the spread is the largest over the smallest of the three '
          'sizes at that thread count. Rebuilds are the Verlet-list rebuilds in the 150 steps '
          '(the same motion crosses the 0.1 h skin sooner when h is larger).\n')
    print('| n | fluid particles | threads | ms/step | ns per particle-step | rebuilds |')
    print('|---:|---:|---:|---:|---:|---:|')
    spread = {}
    for th in (1, 2):
        per_n = {}
        for (f, t, r), d in scale.items():
            if t == th:
                per_n.setdefault(d['nside'], []).append(d)
        for n in sorted(per_n):
            ds = per_n[n]
            t = med([ms(d) for d in ds])
            ns = med([ms(d) * 1e6 / d['n_fluid'] for d in ds])
            spread.setdefault(th, []).append(ns)
            print('| %d | %d | %d | %.2f | %.0f | %d |' % (
                n, ds[0]['n_fluid'], th, t, ns, ds[0]['neighbour_rebuilds']))
    print()
    for th, v in sorted(spread.items()):
        print('- %d thread(s): largest / smallest ns per particle-step = %.2f' % (th, max(v) / min(v)))
    print()

cell = load('cell_c*_t*.json')
if cell:
    print('## The paper-resolution cell (`harness bench cell`)\n')
    print('One step mid-inflation (after 4000 untimed steps), 1000 timed steps, list rebuilds '
          'included; the 4-cell aggregate (`--cells 4`: pectin springs and cell-cell repulsion included) for the '
          'aggregate\'s cost.\n')
    print('| cells | wall + fluid particles | threads | ms/step (mean) | ms/step (median) | steps/s | pair interactions/s |')
    print('|---:|---|---:|---:|---:|---:|---:|')
    for _, d in sorted(cell.items(), key=lambda kv: (kv[1].get('cells', 1), kv[0][1])):
        print('| %d | %d + %d | %d | %.3f | %.3f | %.0f | %.3g |' % (
            d.get('cells', 1), d['n_wall'], d['n_fluid'], d['threads'], d['ms_per_step'],
            d.get('ms_per_step_median', 0), d['steps_per_second'],
            d['pair_interactions_per_second']))
    print()

sim = os.path.join(data, 'simulate_t2.json')
if os.path.exists(sim):
    try:
        d = json.load(open(sim))
        print('## The default `harness simulate` (2 threads)\n')
        print('| status | steps | wall time [s] | steps/s | MCE [%] | mean pressure [kPa] |')
        print('|---|---:|---:|---:|---:|---:|')
        print('| %s | %d | %.1f | %.0f | %.2f | %.1f |' % (
            d['status'], d['steps'], d['wall_seconds'], d['steps_per_second'],
            d['mce_percent'], d['mean_pressure_pa'] / 1e3))
        print()
    except (ValueError, KeyError, TypeError):
        pass


# the six studies before and after a change (bench/study-times.sh), when their summaries are there
studies_dir = os.path.join(data, '..', 'studies')
summaries = []
for name in ('before', 'after'):
    f = os.path.join(studies_dir, name + '.json')
    if os.path.exists(f):
        try:
            summaries.append(json.load(open(f)))
        except ValueError:
            pass
study_total = {}
if len(summaries) == 2:
    before, after = summaries
    print('## The six studies, before and after\n')
    print('Each study of the paper at its resolution (2067 wall / 3082 fluid particles a cell), run with '
          '`harness run --jobs 2 --threads 1` on this machine, one study after the other '
          '(`bash bench/study-times.sh NAME LABEL`, summarised by `bench/study_summary.py` in `studies/`). '
          'Before: %s; after: %s.\n' % (before['label'], after['label']))
    print('| study | runs | before (min) | after (min) | speed-up |')
    print('|---|---:|---:|---:|---:|')
    b_by = {x['name']: x for x in before['studies']}
    tb = ta = 0.0
    for x in after['studies']:
        y = b_by.get(x['name'])
        if y is None:
            continue
        tb += y['seconds']
        ta += x['seconds']
        print('| %s | %d | %.1f | %.1f | %.2fx |' % (
            x['name'], len(x['runs']), y['seconds'] / 60, x['seconds'] / 60, y['seconds'] / x['seconds']))
    print('| **all six** | | **%.1f** | **%.1f** | **%.2fx** |\n' % (tb / 60, ta / 60, tb / ta))
    study_total = {'before': tb, 'after': ta}
    held = [y for y in before['studies'] + after['studies'] if y.get('held_seconds', 0) > 0]
    if held:
        print('Held (SIGSTOP) while the machine did other work, and taken off: %s.\n' % ', '.join(
            '%s %.0f s' % (y['name'], y['held_seconds']) for y in held))
    print('The results side by side: over every run and every state and cell of a study, the largest '
          'difference in A/A0, D/D0 and R/R0 (the seed\'s silhouettes) and in the fresh MCE, and how many '
          'runs end with the same status (and, unstable, the same monitor). Tolerances (issue 24): 0.005, '
          '0.2 percentage points, all.\n')
    print('| study | runs compared | max \\|ΔA/A0\\| | max \\|ΔD/D0\\| | max \\|ΔR/R0\\| | max \\|ΔMCE\\| (pp) '
          '| same status | bit-identical states |')
    print('|---|---:|---:|---:|---:|---:|---:|---:|')
    for x in after['studies']:
        y = b_by.get(x['name'])
        if y is None:
            continue
        common = [r for r in x['runs'] if r in y['runs']]
        dmax = [0.0, 0.0, 0.0]
        dmce = 0.0
        same = ident = 0
        for r in common:
            a, b = x['runs'][r], y['runs'][r]
            same += (a['status'], a['monitor']) == (b['status'], b['monitor'])
            ident += a['states'] == b['states']
            for k, v in a['states'].items():
                w = b['states'].get(k)
                if w is None:
                    continue
                for i in range(3):
                    if v[i] is not None and w[i] is not None:
                        dmax[i] = max(dmax[i], abs(v[i] - w[i]))
            if a['mce_percent'] is not None and b['mce_percent'] is not None:
                dmce = max(dmce, abs(a['mce_percent'] - b['mce_percent']))
        print('| %s | %d | %.4f | %.4f | %.4f | %.3f | %d/%d | %d/%d |' % (
            x['name'], len(common), dmax[0], dmax[1], dmax[2], dmce, same, len(common), ident, len(common)))
    print()
    print('The drying studies\' final state (X/X0 = 0.1) side by side, mean over the runs of each label '
          'group that reached it (cell 0 of a single cell, the mean over the cells of an aggregate):\n')
    print('| study | runs | A/A0 before | A/A0 after | D/D0 before | D/D0 after | R/R0 before | R/R0 after |')
    print('|---|---|---:|---:|---:|---:|---:|---:|')
    for x in after['studies']:
        y = b_by.get(x['name'])
        if y is None or x['name'] not in ('ablation', 'aggregates', 'stability'):
            continue

        def final(run):
            keys = [k for k in run['states'] if k.endswith('/mean')] or \
                [k for k in run['states'] if k.endswith('/0')]
            last = max(keys, key=lambda k: int(k.split('/')[0]), default=None)
            return run['states'][last] if last and int(last.split('/')[0]) >= 9 else None
        finals = [(r, final(x['runs'][r]), final(y['runs'][r])) for r in x['runs'] if r in y['runs']]
        finals = [(r, a, b) for r, a, b in finals if a and b]
        if not finals:
            continue
        mean = lambda vals, i: sum(v[i] for v in vals) / len(vals)
        print('| %s | %d reaching X/X0 = 0.1 | %s |' % (x['name'], len(finals), ' | '.join(
            '%.4f | %.4f' % (mean([b for _, _, b in finals], i), mean([a for _, a, _ in finals], i))
            for i in range(3))))
    print()


# the targets (issue 5), each against the figure above
print('## Against the targets\n')
print('| target | figure | met |')
print('|---|---|---|')


def row(what, value, ok):
    print('| %s | %s | %s |' % (what, value, '-' if ok is None else ('yes' if ok else '**no**')))


for key, label in (('splash-akinci', 'SPlisHSPlasH WCSPH (Akinci)'), ('splash-volmap', 'SPlisHSPlasH WCSPH (volume maps)')):
    mine, cs = per_rep(key, 2), per_rep('cellsph', 2)
    r = med([ms(mine[k]) / ms(cs[k]) for k in mine if k in cs])
    row('2 threads: at least 2x faster than %s' % label, fmt(r, '.2f') + 'x', None if r is None else r >= 2.0)
mine, cs = per_rep('pysph', 2), per_rep('cellsph', 2)
r = med([ms(mine[k]) / ms(cs[k]) for k in mine if k in cs])
row('2 threads: about 4x faster than PySPH', fmt(r, '.2f') + 'x', None if r is None else r >= 4.0)
one, two = per_rep('cellsph', 1), per_rep('cellsph', 2)
r = med([ms(one[k]) / ms(two[k]) for k in one if k in two])
best = (min(ms(d) for d in one.values()) / min(ms(d) for d in two.values())) if one and two else None
if inter:
    ri = med([d['speedup'] for d in inter.values()])
    row('1 -> 2 threads at least 1.8x (interleaved, median over repeats; beside it separate runs: '
        'median of ratios, best over best)',
        '%sx (separate runs %sx, %sx)' % (fmt(ri, '.2f'), fmt(r, '.2f'), fmt(best, '.2f')),
        None if ri is None else ri >= 1.8)
else:
    row('1 -> 2 threads at least 1.8x (median of ratios; best over best beside it)',
        fmt(r, '.2f') + 'x (%sx)' % fmt(best, '.2f'), None if r is None else r >= 1.8)
if scale:
    worst = max(max(v) / min(v) for v in spread.values())
    row('ns per particle-step at 5k, 20k, 100k within 25 %', 'largest / smallest %.2f' % worst, worst <= 1.25)
if os.path.exists(sim):
    try:
        w = json.load(open(sim))['wall_seconds']
        row('default harness simulate under 30 s', '%.1f s' % w, w < 30.0)
    except (ValueError, KeyError, TypeError):
        pass
two_ms = med([ms(d) for d in per_rep('cellsph', 2).values()])
row('dam break n = 27 on 2 threads at half the 4.96 ms a step of 438ae1c (issue 24)', fmt(two_ms, '.2f') + ' ms',
    None if two_ms is None else two_ms <= 4.96 / 2)
if study_total:
    row('the six studies in 45 minutes on 2 cores (issue 24)', '%.1f min (before %.1f)' % (
        study_total['after'] / 60, study_total['before'] / 60), study_total['after'] <= 45 * 60)
print()
