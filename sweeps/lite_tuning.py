"""The learners of the ``lite`` tier's tuning sweep (sweeps/lite_tuning.yaml): Naive at each candidate learning
rate (the few-shot copies use the same rate), and at the chosen rate with other target-sync intervals."""

from lh_bench.agents.baselines import Naive, variant

NaiveLr1e4 = variant(Naive, "NaiveLr1e4", lr=1e-4, few_shot_lr=1e-4)
NaiveLr2p5e4 = variant(Naive, "NaiveLr2p5e4", lr=2.5e-4, few_shot_lr=2.5e-4)
NaiveLr5e4 = variant(Naive, "NaiveLr5e4", lr=5e-4, few_shot_lr=5e-4)
NaiveLr5e5 = variant(Naive, "NaiveLr5e5", lr=5e-5, few_shot_lr=5e-5)
NaiveLr2p5e5 = variant(Naive, "NaiveLr2p5e5", lr=2.5e-5, few_shot_lr=2.5e-5)
NaiveSync20 = variant(Naive, "NaiveSync20", target_sync=20)
NaiveSync150 = variant(Naive, "NaiveSync150", target_sync=150)
NaiveLr1e3 = variant(Naive, "NaiveLr1e3", lr=1e-3, few_shot_lr=1e-3)
NaiveLr5e4Sync150 = variant(Naive, "NaiveLr5e4Sync150", lr=5e-4, few_shot_lr=5e-4, target_sync=150)
