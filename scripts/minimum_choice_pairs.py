#!/usr/bin/python3
"""The fused pose with --geometric-minimum choose against reported, from two eval JSONL files of
the same pairs (the first with the geometric records too): the pairs where geometry had more than
one likely minimum (the planar twin), those where the network chose another one, and the means
over all pairs and over those where geometry gave a pose.

scripts/minimum_choice_pairs.py CHOOSE.jsonl REPORTED.jsonl"""
import json, sys
def load(p, method):
    out = {}
    for l in open(p):
        r = json.loads(l)
        if r.get("method") == method: out[r["line"]] = r
    return out
choose = load(sys.argv[1], "fused"); reported = load(sys.argv[2], "fused"); geo = load(sys.argv[1], "geometric")
multi = [k for k, r in choose.items() if "geometric_minimum" in r]
moved = [k for k in multi if choose[k]["geometric_minimum"]["index"] != 0]
def m(rs, key): return sum(r[key] for r in rs) / max(1, len(rs))
def mx(r): return max(r["err_R"], r["err_t"])
print(f"pairs with >1 likely minimum: {len(multi)}; network chose another than the solver's: {len(moved)}")
for name, keys in (("multi", multi), ("moved", moved)):
    g = [geo[k] for k in keys]; c = [choose[k] for k in keys]; r = [reported[k] for k in keys]
    print(f"{name:6s} n={len(keys):3d}  geometric R/t mean {m(g,'err_R'):.3f}/{m(g,'err_t'):.3f}"
          f"  fused reported {m(r,'err_R'):.3f}/{m(r,'err_t'):.3f}  fused choose {m(c,'err_R'):.3f}/{m(c,'err_t'):.3f}")
better = sum(mx(choose[k]) < mx(reported[k]) - 1 for k in moved)
worse = sum(mx(choose[k]) > mx(reported[k]) + 1 for k in moved)
print(f"moved: max(R,t) better by >1 deg on {better}, worse on {worse}")
for k in moved:
    c = choose[k]
    print(f"  line {k}: p={c['geometric_minimum']['probability']:.3f} geometric {geo[k]['err_R']:.2f}/{geo[k]['err_t']:.2f}"
          f" reported {reported[k]['err_R']:.2f}/{reported[k]['err_t']:.2f} choose {c['err_R']:.2f}/{c['err_t']:.2f}")
# the whole set and the pairs where geometry succeeds
ok = [k for k, r in geo.items() if r["status"] == "success"]
for name, d in (("choose", choose), ("reported", reported)):
    print(f"{name:8s} all: R/t mean {m(d.values(),'err_R'):.3f}/{m(d.values(),'err_t'):.3f};"
          f" geometry ok ({len(ok)}): {m([d[k] for k in ok],'err_R'):.3f}/{m([d[k] for k in ok],'err_t'):.3f}")
print(f"geometric geometry ok: {m([geo[k] for k in ok],'err_R'):.3f}/{m([geo[k] for k in ok],'err_t'):.3f}")
