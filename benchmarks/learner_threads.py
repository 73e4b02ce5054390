"""A user-style torch learner's smoke run with torch's threads pinned (the harness's default) and unpinned.

``python benchmarks/learner_threads.py [--repeats R] [--png FILE] [--json FILE]`` runs
``lh-bench run smoke --agent examples/torch_learner.py:MLPLearner --budget smoke`` in fresh processes without
``OMP_NUM_THREADS``, ``MKL_NUM_THREADS`` or ``NUMBA_NUM_THREADS`` in their environment, alternating:

- ``pinned``: as shipped (torch 1 thread beside Numba's, re-pinned before every policy call);
- ``unpinned``: the same with :func:`lh_bench.harness.threads.configure` made a no-op (torch's default: one
  thread per core, reset to Numba's count by its parallel regions).

It prints the wall time of each run and the mean seconds per training epoch (events.jsonl), and can write them as
JSON and as a bar chart (docs/performance.md shows one).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
LEARNER = f"{REPO / 'examples' / 'torch_learner.py'}:MLPLearner"
UNPIN = "import sys, lh_bench.harness.threads as t; t.configure = lambda *a, **k: {}; from lh_bench.cli import main; "


def one_run(mode: str, out: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")}
    args = ["run", "smoke", "--agent", LEARNER, "--budget", "smoke", "--out", str(out), "--quiet"]
    code = UNPIN if mode == "unpinned" else "import sys; from lh_bench.cli import main; "
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code + f"sys.exit(main({args!r}))"], env=env, check=True,
                   capture_output=True)  # fmt: skip
    wall = time.perf_counter() - t0
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    epochs = [e["seconds"] for e in events if e["event"] == "epoch"]
    evals = [e["seconds"] for e in events if e["event"] == "evaluation"]
    return {"mode": mode, "wall_s": wall, "epoch_s": sum(epochs) / len(epochs), "evaluation_s": sum(evals) / len(evals)}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--json", default=None)
    p.add_argument("--png", default=None)
    args = p.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            for mode in ("pinned", "unpinned") if r % 2 == 0 else ("unpinned", "pinned"):
                row = one_run(mode, Path(tmp) / f"{mode}-{r}")
                rows.append(row)
                print(f"{mode:9s} wall {row['wall_s']:6.1f} s  epoch {row['epoch_s']:.3f} s  "
                      f"evaluation {row['evaluation_s']:.2f} s", flush=True)  # fmt: skip
    info = {"cores": len(os.sched_getaffinity(0)), "load_average": os.getloadavg(), "runs": rows}
    if args.json:
        Path(args.json).write_text(json.dumps(info, indent=2) + "\n")
    if args.png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 3, figsize=(9, 3))
        for ax, key, title in zip(axes, ("wall_s", "epoch_s", "evaluation_s"), ("smoke run", "training epoch",
                                                                             "evaluation")):  # fmt: skip
            for i, mode in enumerate(("pinned", "unpinned")):
                vals = [r[key] for r in rows if r["mode"] == mode]
                ax.bar(i, sum(vals) / len(vals), color=("tab:green", "tab:red")[i])
                ax.plot([i] * len(vals), vals, "k.", ms=4)
            ax.set_xticks([0, 1], ["pinned", "unpinned"])
            ax.set_title(f"{title} (s)")
        fig.suptitle(f"MLPLearner, smoke task, {info['cores']} cores, load {info['load_average'][0]:.1f}")
        fig.tight_layout()
        fig.savefig(args.png, dpi=90)


if __name__ == "__main__":
    main()
