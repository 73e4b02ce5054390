#!/usr/bin/env bash
# Regenerate every shipped task spec from the shipped cross-play matrix, for the pool's default learner.
#   bash tasks/make_all.sh            (from the repository root; overwrites tasks/*.yaml)
# The validation task takes partners that no benchmark task uses (as partner or held-out agent).
set -euo pipefail
cd "$(dirname "$0")"
learner=$(python -c "from lh_bench.harness.pool.manifest import load_pool; print(load_pool().default_learner)")
# Never partners: the learner's starting point, the agents fine-tuned from it and its distilled student (their
# conventions are the learner's). The fine-tuned ones are their own groups and the student a copy of the learner,
# so they are kept out of the held-out agents too; the starting point shares the learner's group and may be the
# held-out agent of a seen group (Intra-CP).
never=(r2d2-iql-t1-s1 r2d2-iql-op-t1-s1 r2d2-iql-aux-t1-s1 r2d2-iql-value-h128-s1)
not_held_out=(r2d2-iql-op-t1-s1 r2d2-iql-aux-t1-s1 r2d2-iql-value-h128-s1)
make() {  # make ID DIFFICULTY PARTNERS [EXTRA EXCLUDES...]
    local id=$1 difficulty=$2 k=$3
    shift 3
    lh-bench tasks make --difficulty "$difficulty" --partners "$k" --learner "$learner" \
        --exclude "${never[@]}" "$@" --held-out 4 --held-out-seen 1 --not-held-out "${not_held_out[@]}" \
        --id "$id" --version 2 \
        --out "$id.yaml" --force
}
make easy easy 5
make hard hard 5
make ten hard 10
make smoke hard 2
used=$(python - <<'EOF'
import yaml
ids = set()
for name in ("easy", "hard", "ten", "smoke"):
    spec = yaml.safe_load(open(f"{name}.yaml"))
    ids.update(spec["partners"])
    ids.update(spec.get("held_out") or [])
    ids.update(spec.get("held_out_seen") or [])
print(" ".join(sorted(ids)))
EOF
)
# shellcheck disable=SC2086
make validation hard 3 $used
