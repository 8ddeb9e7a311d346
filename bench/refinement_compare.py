"""Change C's stage 1 (docs/diagnosis.md): before against C on the datasets both diagnosed, from the verdicts of
bench/refinement_calibration.py gathered in one JSON-lines file (a field ``variant``: before or C).

    python3 bench/refinement_compare.py bench/results/refinement-calibration-stage1.jsonl
"""
import json
import sys

import numpy as np
from scipy import stats

HIDDEN=[("a",0.3),("a",1.5),("b",0.4),("b",2.5),("c",-1.2),("c",0.6)]
res={'before': {}, 'C': {}}
for line in open(sys.argv[1]):
    r=json.loads(line)
    res[r.pop('variant')][f"{r['kind']}-{r['k']}"]=r
common=sorted(set(res['before'])&set(res['C']))
print(len(common),'datasets in both')
print('| | null claims (rate, 95 % upper) | null single p < 0.05 / 0.01 / 0.0025 | top-1 right | a wrong claim | inside 68 % | inside 95 % | runs per diagnosis |')
print('|---|---|---|---|---|---|---|---|')
for v in ('before','C'):
    rs=[res[v][k] for k in common]
    n=[r for r in rs if r['kind']=='null']; h=[r for r in rs if r['kind']=='hidden']
    c=sum(bool(r['claimed']) for r in n); up=stats.beta.ppf(0.975,c+1,len(n)-c)
    ps=np.array([p for r in n for p in r['p_values'].values()])
    print(f"| {v} | {c} of {len(n)} ({c/len(n):.1%}, ≤ {up:.1%}) | {' / '.join(f'{np.mean(ps<q):.1%}' for q in (0.05,0.01,0.0025))} | {sum(r['top1'] for r in h)} of {len(h)} | {sum(bool(r['claimed']) and not r['top1'] for r in h)} | {sum(r['in68'] for r in h)} | {sum(r['in95'] for r in h)} | {np.mean([r['runs'] for r in rs]):.1f} |")
print("")
print('| hidden | top-1 before → C | in 68 % before → C | in 95 % before → C | median ν at the fit before → C |\n|---|---|---|---|---|')
for e,x in HIDDEN:
    out=[]
    for v in ('before','C'):
        rs=[res[v][k] for k in common if res[v][k]['kind']=='hidden' and (res[v][k]['effect'],res[v][k]['strength'])==(e,x)]
        dof=[r['dof'] for r in rs if r['dof'] is not None]
        out.append((sum(r['top1'] for r in rs),sum(r['in68'] for r in rs),sum(r['in95'] for r in rs),np.median(dof) if dof else float('nan'),len(rs)))
    b,a=out
    print(f"| {e} {x:g} ({b[4]}) | {b[0]} → {a[0]} | {b[1]} → {a[1]} | {b[2]} → {a[2]} | {b[3]:.1f} → {a[3]:.1f} |")
