"""The reach table of docs/diagnosis.md ("The reach on held-out cases") from a bench/hidden_coverage.py summary: per
dataset its reach and verdict, per case how many lie beyond their reach and are named first there and inside.

    python3 bench/reach_table.py bench/results/reach-test/hidden-coverage-from601.json
"""
import json, sys, collections
s = json.load(open(sys.argv[1]))
rows = s["rows"]
print("| case | data packing | reach | beyond reach | claimed | fit (68 % / 95 %) | in 68 / 95 |")
print("|---|---|---|---|---|---|---|")
for r in rows:
    cl = ", ".join(f"{e} {x:.3g}" for e, x in zip(r["claimed"], r["strengths"])) or "none"
    reach = "none in range" if r["reach"] is None else f"{r['reach']:.3g}"
    print(f"| {r['effect']} {r['strength']:g} ({r['noise']:.0%}) | {r['data_seed']} | {reach} | {'y' if r['beyond_reach'] else 'n'} | {cl} | "
          f"{r['fit']:.3g} ({r['interval68'][0]:.3g}–{r['interval68'][1]:.3g} / {r['interval95'][0]:.3g}–{r['interval95'][1]:.3g}) | "
          f"{'y' if r['in68'] else 'n'} / {'y' if r['in95'] else 'n'} |")
by = collections.defaultdict(list)
for r in rows: by[(r["effect"], r["strength"])].append(r)
print()
print("| case | beyond reach | named first | named first, beyond | named first, inside |")
print("|---|---|---|---|---|")
for k, rs in by.items():
    b = [r for r in rs if r["beyond_reach"]]; i = [r for r in rs if not r["beyond_reach"]]
    print(f"| {k[0]} {k[1]:g} | {len(b)} of {len(rs)} | {sum(r['top1'] for r in rs)} | {sum(r['top1'] for r in b)} of {len(b)} | {sum(r['top1'] for r in i)} of {len(i)} |")
b = [r for r in rows if r["beyond_reach"]]; i = [r for r in rows if not r["beyond_reach"]]
print(f"all: beyond {len(b)}, named first {sum(r['top1'] for r in b)}; inside {len(i)}, named first {sum(r['top1'] for r in i)}; in68 {sum(r['in68'] for r in rows)}, in95 {sum(r['in95'] for r in rows)} of {len(rows)}")
print("nulls:", [(n["case"], n["claimed"], round(n["best_p"], 4)) for n in s["nulls"]], "claims", s["null_claims"])
print("synth_s", s["synth_s"], "diagnose_s", s["diagnose_s"])
