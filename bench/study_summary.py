"""Summarises one timed run of the six studies (bench/study-times.sh) as JSON on stdout: each study's
wall time and statuses, and every run's headline results (per state and cell: A/A0, D/D0, R/R0 of the
seed's silhouette definitions; the fresh MCE; the status and the monitor that ended it), so that
bench/performance_report.py can set two such runs side by side.

Usage: python3 bench/study_summary.py OUT TIMES LABEL [PAUSES]
  OUT    the folder the studies were run under (runs/<study>/ inside it)
  TIMES  lines `<study> rc=<rc> <seconds> s <HH:MM:SS UTC> [<start> <end> epoch]`, as
         bench/study-times.sh writes them
  LABEL  what this run is (e.g. "before (34cd6ea)")
  PAUSES optional lines `stop <epoch>` / `cont <epoch>`: intervals the studies were held
         (SIGSTOP) while the machine did other work; they are taken off the study they fell in
Reads the Parquet files with pyarrow (`pip install pyarrow`).
"""
import datetime
import glob
import json
import os
import sys

import pyarrow.parquet as pq

out, times_file, label = sys.argv[1], sys.argv[2], sys.argv[3]
pauses = []
if len(sys.argv) > 4 and os.path.exists(sys.argv[4]):
    stop = None
    for line in open(sys.argv[4]):
        kind, t = line.split()
        if kind == 'stop':
            stop = float(t)
        elif stop is not None:
            pauses.append((stop, float(t)))
            stop = None

studies = []
for line in open(times_file):
    parts = line.split()
    if len(parts) < 4 or parts[0] == 'ALLDONE':
        continue
    name, seconds, clock = parts[0], float(parts[2]), parts[4]
    if len(parts) >= 7:
        start, end = float(parts[5]), float(parts[6])
    else:
        # only the clock time it ended at (UTC, on the day the file was last written)
        day = datetime.datetime.fromtimestamp(os.path.getmtime(times_file), datetime.timezone.utc).date()
        end = datetime.datetime.combine(day, datetime.time.fromisoformat(clock),
                                        datetime.timezone.utc).timestamp()
        start = end - seconds
    held = sum(max(0.0, min(b, end) - max(a, start)) for a, b in pauses)
    runs = {}
    for rd in sorted(glob.glob(os.path.join(out, name, 'run_id=*'))):
        rid = os.path.basename(rd)[len('run_id='):]
        try:
            rj = json.load(open(os.path.join(rd, 'run.json')))
        except (OSError, ValueError):
            continue
        reason = rj.get('reason') or ''
        run = {
            'label': rj.get('label'),
            'status': rj.get('status'),
            'monitor': reason.split(':')[0] if rj.get('status') == 'unstable' else None,
            'wall_seconds': rj.get('wall_seconds'),
            'mce_percent': (rj.get('summary') or {}).get('mce_percent'),
            'states': {},
        }
        sp = os.path.join(rd, 'states.parquet')
        if os.path.exists(sp):
            t = pq.read_table(sp).to_pydict()
            for i in range(len(t['state'])):
                cell = 'mean' if t['cell'][i] is None else str(t['cell'][i])
                run['states']['%d/%s' % (t['state'][i], cell)] = [
                    t['area_ratio'][i], t['diameter_ratio'][i], t['roundness_ratio'][i]]
        runs[rid] = run
    studies.append({'name': name, 'seconds': seconds - held, 'held_seconds': held,
                    'exit': parts[1], 'runs': runs})

json.dump({'label': label, 'studies': studies}, sys.stdout, indent=1)
print()
