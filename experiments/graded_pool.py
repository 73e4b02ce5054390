"""Build the proposed default rule pool (graded ring + five Walton-Rivers agents), measure its cross-play matrix
and print the statistics of experiments/REPORT.md.

    NUMBA_NUM_THREADS=1 python experiments/graded_pool.py --games 500 --seed 0      # about 5 min on 1 core
    python experiments/graded_pool.py --from-csv experiments/proposed_cp.csv        # statistics only

Deals: ``lh_bench.suite.crossplay.deal_plan(games, seed)``, the plan of the shipped matrix (suite/data/); each
unordered pair is played once on those deals and mirrored; the diagonal is self-play. Statistics use the
symmetrised matrix without its diagonal (unordered pairs). Writes experiments/proposed_pool.txt (id, family,
self-play), experiments/proposed_cp.csv (+ _sem.csv, .json) and experiments/proposed_stats.json.
"""

from __future__ import annotations

import argparse
import itertools
import json
import time
from pathlib import Path

import numpy as np

from lh_bench.agents.rule_games import play_rule_matrix
from lh_bench.agents.rule_pool import PROPOSED_POOL, get_rule_agent, graded_readings
from lh_bench.suite.crossplay import CPMatrix, deal_plan, load_cp_csv
from lh_bench.suite.rules import OUT_OF_LIFE_TOKENS

HERE = Path(__file__).resolve().parent
BANDS = (0, 2, 5, 10, 15, 20, 25.01)
BAND_NAMES = ("0-2", "2-5", "5-10", "10-15", "15-20", "20-25")
PAPER_BANDS = (17.1, 6.7, 10.5, 15.4, 32.9, 17.5)


def measure(ids: list[str], games: int, seed: int) -> tuple[CPMatrix, np.ndarray]:
    """The CP matrix and the bomb-out rate of every pair (float64[N, N], share of games lost to 3 misplays)."""
    specs = [get_rule_agent(i) for i in ids]
    n = len(ids)
    iu, ju = np.triu_indices(n)
    seeds, seat = deal_plan(games, seed)
    scores, status = play_rule_matrix(specs, np.stack([iu, ju], axis=1), seeds, seat, return_status=True)
    scores = scores.astype(np.float64)
    mean, sem, bombs = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    mean[iu, ju] = mean[ju, iu] = scores.mean(axis=1)
    sem[iu, ju] = sem[ju, iu] = scores.std(axis=1, ddof=1) / np.sqrt(games)
    bombs[iu, ju] = bombs[ju, iu] = (status == OUT_OF_LIFE_TOKENS).mean(axis=1)
    return CPMatrix(list(ids), mean, sem, games, seed), bombs


def band_shares(v: np.ndarray) -> np.ndarray:
    """Percent of values in each CP band (0-2, 2-5, 5-10, 10-15, 15-20, 20-25; left-closed)."""
    return np.histogram(v, BANDS)[0] / max(len(v), 1) * 100


def reading_distance(a: str, b: str) -> int | None:
    """Number of the 10 hint readings two graded agents disagree on (None unless both are graded)."""
    if not (a.startswith("gr-") and b.startswith("gr-")):
        return None
    ra, rb = graded_readings(a), graded_readings(b)
    return sum(x != y for x, y in zip(ra[:10], rb[:10]))


def has_flags(agent_id: str) -> bool:
    """A graded id with robustness flags (-t2, -r, -k)."""
    return len(agent_id.split("-")) > 5


def pool_stats(ids: list[str], fams: list[str], M: np.ndarray, bombs: np.ndarray | None = None) -> dict:
    n = len(ids)
    S = (M + M.T) / 2
    iu, ju = np.triu_indices(n, 1)
    v = S[iu, ju]
    fam = np.array(fams)
    same = fam[iu] == fam[ju]
    out = {
        "agents": n,
        "pairs": int(len(v)),
        "bands": dict(zip(BAND_NAMES, np.round(band_shares(v), 1).tolist())),
        "share_5_15": round(float(((v >= 5) & (v < 15)).mean() * 100), 1),
        "share_15_25": round(float((v >= 15).mean() * 100), 1),
        "mean": round(float(v.mean()), 2),
        "median": round(float(np.median(v)), 2),
        "within_family": round(float(v[same].mean()), 2),
        "between_family": round(float(v[~same].mean()), 2),
    }
    out["between_over_within"] = round(out["between_family"] / out["within_family"], 3)
    sp = np.diag(M)
    out["self_play"] = {"mean": round(float(sp.mean()), 2), "min": round(float(sp.min()), 2)}
    out["self_play"].update({f"below_{t}": int((sp < t).sum()) for t in (12, 15, 17)})
    # graded property: mean CP by the number of readings two graded agents disagree on; split by whether
    # neither agent has a robustness flag ("plain") or at least one has
    by_d: dict[int, dict[str, list[float]]] = {}
    for i, j in zip(iu, ju):
        d = reading_distance(ids[i], ids[j])
        if d is not None:
            kind = "flagged" if has_flags(ids[i]) or has_flags(ids[j]) else "plain"
            row = by_d.setdefault(d, {"all": [], "plain": [], "flagged": [], "bombs": []})
            row["all"].append(S[i, j])
            row[kind].append(S[i, j])
            if bombs is not None:
                row["bombs"].append(bombs[i, j])
    out["cp_by_distance"] = {
        int(d): {
            "pairs": len(x["all"]),
            "mean": round(float(np.mean(x["all"])), 2),
            "sd": round(float(np.std(x["all"])), 2),
            "plain": round(float(np.mean(x["plain"])), 2) if x["plain"] else None,
            "flagged": round(float(np.mean(x["flagged"])), 2) if x["flagged"] else None,
            "bomb_rate": round(float(np.mean(x["bombs"])), 3) if x["bombs"] else None,
        }
        for d, x in sorted(by_d.items())
    }
    # family blocks
    F = list(dict.fromkeys(fams))
    blocks = np.zeros((len(F), len(F)))
    for a, fa in enumerate(F):
        for b, fb in enumerate(F):
            blk = S[np.ix_(fam == fa, fam == fb)]
            blocks[a, b] = blk[~np.eye(len(blk), dtype=bool)].mean() if a == b else blk.mean()
    out["families"] = F
    out["family_blocks"] = np.round(blocks, 2).tolist()
    return out


def teacher_rows(ids, fams, M, lo=3.0, hi=12.0):
    """Per agent: share of the other agents at CP [lo, hi), the families they come from, self-play."""
    S = (M + M.T) / 2
    fam = np.array(fams)
    rows = []
    for a in range(len(ids)):
        others = np.arange(len(ids)) != a
        sel = others & (S[a] >= lo) & (S[a] < hi)
        rows.append(
            {
                "id": ids[a],
                "family": fams[a],
                "sp": float(M[a, a]),
                "share_3_12": float(sel.sum() / others.sum()),
                "families_3_12": len(set(fam[sel])),
                "share_5_15": float((others & (S[a] >= 5) & (S[a] < 15)).sum() / others.sum()),
                "bands": band_shares(S[a][others]).round(1).tolist(),
            }
        )
    return rows


def pick_default_teacher(ids, fams, M):
    """The graded agent with SP >= 17 whose row has the largest share at CP 3-12 (>= 4 families), ties: SP."""
    rows = [r for r in teacher_rows(ids, fams, M) if r["id"].startswith("gr-") and r["sp"] >= 17]
    rows = [r for r in rows if r["families_3_12"] >= 4 and not has_flags(r["id"])]
    return max(rows, key=lambda r: (round(r["share_3_12"], 3), r["sp"]))


def pick_cluster_teachers(ids, fams, M, k=3, exclude=()):
    """k plain graded agents (no robustness flags) with SP >= 17 from k different families minimising
    max CP(a, b) / min(SP_a, SP_b) over the k(k-1)/2 pairs."""
    sp = np.diag(M)
    S = (M + M.T) / 2
    cand = [
        i for i, a in enumerate(ids) if a.startswith("gr-") and sp[i] >= 17 and not has_flags(a) and a not in exclude
    ]
    best = None
    for combo in itertools.combinations(cand, k):
        if len({fams[i] for i in combo}) < k:
            continue
        r = max(S[a, b] / min(sp[a], sp[b]) for a, b in itertools.combinations(combo, 2))
        key = (round(r, 3), -sum(sp[i] for i in combo))
        if best is None or key < best[0]:
            best = (key, combo)
    combo = best[1]
    return [ids[i] for i in combo], float(best[0][0])


def report(ids, fams, M, bombs=None, out_json: Path | None = None) -> dict:
    st = pool_stats(ids, fams, M, bombs)
    print(f"{st['agents']} agents, {st['pairs']} unordered pairs (symmetrised, diagonal excluded)")
    print("CP band      " + " ".join(f"{b:>6}" for b in BAND_NAMES))
    print("this pool  % " + " ".join(f"{st['bands'][b]:6.1f}" for b in BAND_NAMES))
    print("paper      % " + " ".join(f"{b:6.1f}" for b in PAPER_BANDS))
    print(
        f"share 5-15: {st['share_5_15']}%  15-25: {st['share_15_25']}%  mean {st['mean']}  median {st['median']}  "
        f"within-family {st['within_family']}  between-family {st['between_family']} "
        f"(ratio {st['between_over_within']})"
    )
    print(f"self-play: {st['self_play']}")
    print("mean CP by the number of differing readings (graded agents):")
    print("   d   mean    sd  pairs  plain pairs  with a flagged agent  bomb-out rate")
    for d, x in st["cp_by_distance"].items():
        pl = "-" if x["plain"] is None else f"{x['plain']:.2f}"
        fl = "-" if x["flagged"] is None else f"{x['flagged']:.2f}"
        br = "-" if x["bomb_rate"] is None else f"{x['bomb_rate']:.3f}"
        print(f"  {d:2d} {x['mean']:6.2f} {x['sd']:5.2f} {x['pairs']:6d} {pl:>12} {fl:>21} {br:>14}")
    print("family blocks (diagonal: between different members):")
    for f, row in zip(st["families"], st["family_blocks"]):
        print(f"  {f:24s} " + " ".join(f"{x:5.1f}" for x in row))
    t = pick_default_teacher(ids, fams, M)
    S = (M + M.T) / 2
    fam = np.array(fams)
    a = ids.index(t["id"])
    per_fam = {}
    for f in dict.fromkeys(fams):
        sel = (fam == f) & (np.arange(len(ids)) != a)
        per_fam[f] = band_shares(S[a][sel]).astype(float) * sel.sum() / 100
    t["band_counts_by_family"] = {f: np.round(c).astype(int).tolist() for f, c in per_fam.items()}
    print(
        f"default-learner teacher: {t['id']} (SP {t['sp']:.2f}): {t['share_3_12'] * 100:.1f}% of the pool at CP 3-12 "
        f"from {t['families_3_12']} families, {t['share_5_15'] * 100:.1f}% at 5-15; bands {t['bands']}"
    )
    for f, c in t["band_counts_by_family"].items():
        print(f"    {f:24s} {c}")
    clusters, ratio = pick_cluster_teachers(ids, fams, M, 3, exclude=(t["id"],))
    print(f"cluster teachers (max CP / min SP = {ratio:.3f}):")
    for i in clusters:
        print(f"    {i:32s} {fams[ids.index(i)]:22s} SP {M[ids.index(i), ids.index(i)]:.2f}")
    for x, y in itertools.combinations(clusters, 2):
        print(f"    CP({x}, {y}) = {S[ids.index(x), ids.index(y)]:.2f}")
    st["default_teacher"] = t
    st["cluster_teachers"] = {
        "ids": clusters,
        "sp": [float(M[ids.index(i), ids.index(i)]) for i in clusters],
        "max_cp_over_sp": ratio,
        "pair_cp": {f"{x} | {y}": float(S[ids.index(x), ids.index(y)]) for x, y in itertools.combinations(clusters, 2)},
    }
    if out_json:
        out_json.write_text(json.dumps(st, indent=1) + "\n")
    return st


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--games", type=int, default=500)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(HERE / "proposed_cp.csv"))
    ap.add_argument("--from-csv", help="skip the games; read this matrix")
    a = ap.parse_args(argv)
    ids = list(PROPOSED_POOL)
    fams = [get_rule_agent(i).family for i in ids]
    if a.from_csv:
        m = load_cp_csv(a.from_csv)
        assert m.ids == ids, "the CSV holds another pool"
        M = m.mean
        bp = Path(a.from_csv).with_name(Path(a.from_csv).stem + "_bombs.csv")
        bombs = load_cp_csv(bp).mean if bp.exists() else None
    else:
        t0 = time.perf_counter()
        cp, bombs = measure(ids, a.games, a.seed)
        print(f"measured {len(ids)} agents x {a.games} games per pair in {time.perf_counter() - t0:.0f} s")
        out = Path(a.out)
        cp.to_csv(out, out.with_name(out.stem + "_sem.csv"))
        CPMatrix(ids, bombs, bombs * 0, a.games, a.seed).to_csv(out.with_name(out.stem + "_bombs.csv"))
        M = cp.mean
        lines = ["# id family self_play  (proposed default rule pool; experiments/graded_pool.py)"]
        lines += [f"{i} {f} {M[k, k]:.2f}" for k, (i, f) in enumerate(zip(ids, fams))]
        out.with_name(out.stem.replace("_cp", "") + "_pool.txt").write_text("\n".join(lines) + "\n")
    report(ids, fams, M, bombs, Path(a.out).with_name(Path(a.out).stem.replace("_cp", "") + "_stats.json"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
