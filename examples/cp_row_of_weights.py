"""Where do trained agents that are not pool agents sit in the pool? Their cross-play rows on the shipped matrix.

Each weights file (a ``.pt`` written by ``lh-bench pool train``) joins the default pool as an extra learned agent
and plays every pool agent on the shipped matrix's 500 deals (seed 0); every pair of two pool agents is copied
from the shipped matrix, not replayed. The extras come after the pool's agents, so each pool agent keeps the
"row" seat of the deal plan, as in the shipped matrix. Usage::

    python examples/cp_row_of_weights.py --out rows.csv ID=path/to/agent.pt [ID=...] \\
        [--compare A B [A B ...]]

writes the (pool + extras) matrix to ``rows.csv`` and its s.e.m. to ``rows_sem.csv``, prints each extra's
self-play, and for each ``--compare`` pair (pool ids or extra ids) how far their symmetrised rows are apart over
the pool agents that are neither: the mean absolute difference, the number of agents whose two pairs differ by
more than 3 standard errors (each pair is one mirrored block of games, so a difference's noise is the two pairs'
s.e.m. combined) and the correlation. docs/pool.md (the other-play experiment) shows it in use.
"""

import argparse
import os

import numpy as np

from lh_bench.files import sha256_file
from lh_bench.harness.pool.cp_bands import symmetrised
from lh_bench.harness.pool.crossplay import compute_cp, load_default_cp
from lh_bench.harness.pool.manifest import POOL_DIR, Pool, PoolAgent, load_pool


def extra_agent(spec: str, like: PoolAgent) -> PoolAgent:
    """``ID=FILE.pt`` -> a manifest entry for the file (architecture and encoding of ``like``)."""
    agent_id, sep, path = spec.partition("=")
    if not sep or not agent_id or not path.endswith(".pt"):
        raise SystemExit(f"expected ID=FILE.pt, got {spec!r}")
    return PoolAgent(
        id=agent_id, kind="learned", family=f"extra-{agent_id}", method="extra", architecture=like.architecture,
        encoding=like.encoding, weights=os.path.relpath(os.path.abspath(path), POOL_DIR), sha256=sha256_file(path),
    )  # fmt: skip


def compare_rows(ids: list[str], mean: np.ndarray, sem: np.ndarray, a: str, b: str, over: list[str]) -> dict:
    """Rows of ``a`` and ``b`` (mean and sem float64[N, N] over ``ids``) compared over the agents ``over``."""
    sym = symmetrised(mean)
    ia, ib, cols = ids.index(a), ids.index(b), [ids.index(c) for c in over]
    d = sym[ia, cols] - sym[ib, cols]
    noise = np.sqrt(sem[ia, cols] ** 2 + sem[ib, cols] ** 2)
    return {
        "agents": len(cols),
        "mean_abs_difference": float(np.abs(d).mean()),
        "differ_by_3_sem": int((np.abs(d) > 3 * noise).sum()),
        "correlation": float(np.corrcoef(sym[ia, cols], sym[ib, cols])[0, 1]),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("extras", nargs="+", metavar="ID=FILE.pt")
    ap.add_argument("--out", required=True, help="CSV of the (pool + extras) matrix; s.e.m. to *_sem.csv")
    ap.add_argument("--compare", nargs="+", default=[], metavar="ID", help="pairs of ids whose rows to compare")
    args = ap.parse_args()
    if len(args.compare) % 2:
        raise SystemExit("--compare takes pairs of ids")
    pool = load_pool()
    like = next(pool.get(i) for i in pool.ids if pool.get(i).kind == "learned")
    extras = [extra_agent(s, like) for s in args.extras]
    both = Pool(pool.name, pool.version, list(pool.agents.values()) + extras, pool.path, pool.default_learner)
    m = compute_cp(both, games=500, seed=0, use_cache=False, reuse=load_default_cp())
    m.to_csv(args.out, args.out[:-4] + "_sem.csv" if args.out.endswith(".csv") else args.out + ".sem.csv")
    for e in extras:
        i = m.ids.index(e.id)
        print(f"{e.id}: self-play {m.mean[i, i]:.2f} on the matrix's deals")
    named = set(args.compare)
    over = [i for i in pool.ids if i not in named]
    for a, b in zip(args.compare[::2], args.compare[1::2]):
        r = compare_rows(m.ids, m.mean, m.sem, a, b, over)
        print(
            f"{a} vs {b}: over {r['agents']} agents, mean |difference| {r['mean_abs_difference']:.2f}, "
            f"{r['differ_by_3_sem']} differ by more than 3 s.e.m., correlation {r['correlation']:.3f}"
        )


if __name__ == "__main__":
    main()
