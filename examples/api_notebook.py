# %% [markdown]
# # lh-bench from Python
#
# A notebook in the percent format (open it in Jupyter with jupytext, or run it as a script:
# `python examples/api_notebook.py`). Each cell is one step of docs/python-api.md; `tests/test_api.py` runs it.
# `LH_BENCH_EXAMPLE_OUT` names the folder the run goes into (default: a new temporary folder).

# %%
import os
import sys
import tempfile
from pathlib import Path

import lh_bench

HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path("examples").resolve()
OUT = Path(os.environ.get("LH_BENCH_EXAMPLE_OUT") or tempfile.mkdtemp(prefix="lh-bench-"))

# %% [markdown]
# ## 1. A policy against some pool agents
# `evaluate` plays greedy games on fixed deals: every partner gets the same deals and seats.

# %%
scores = lh_bench.evaluate(f"{HERE / 'random_agent.py'}:RandomAgent", ["piers", "iggi"], games=64)
print(scores)

# %% [markdown]
# ## 2. A learner on the shipped smoke task
# A learner is a spec string or a class defined at the top level of a module or notebook. `overrides` are the
# command line's `--set`, `learner_args` its `--learner-arg`.

# %%
sys.path.insert(0, str(HERE))
from torch_learner import MLPLearner  # noqa: E402

results = lh_bench.run(
    "smoke",
    MLPLearner,
    budget="smoke",
    seeds=[1, 2],
    out=OUT / "mlp",
    overrides={"budget.eval_games": 16, "budget.epochs_per_task": 1},
    learner_args={"hidden": 32},
)
print(results)
print(results.table(fmt="md"))

# %% [markdown]
# ## 3. Results as pandas
# `to_pandas()`: the final metrics per seed; `metrics()`: metrics.csv, every training diagnostic and evaluation.

# %%
final = results.to_pandas()
print(final[["zero_shot.A", "zero_shot.F", "few_shot.A"]])
metrics = results.metrics()
losses = metrics[(metrics.phase == "train") & (metrics.metric == "loss")]
print(losses.groupby(["seed", "global_epoch"]).value.mean())

# %% [markdown]
# ## 4. Reading a run later

# %%
again = lh_bench.load_results(OUT / "mlp")
assert again.final() == results.final()
print(again.final()["zero_shot.A"])
