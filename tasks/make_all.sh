#!/usr/bin/env bash
# Regenerate every shipped task spec from the shipped cross-play matrix, for the pool's default learner.
#   bash tasks/make_all.sh            (from the repository root; overwrites tasks/*.yaml)
# The validation task takes partners that no benchmark task uses (as partner or held-out agent).
set -euo pipefail
cd "$(dirname "$0")"
learner=$(python -c "from lh_bench.harness.pool.manifest import load_pool; print(load_pool().default_learner)")
# Never partners or held-out agents: agents that score 0 with anyone, and agents fine-tuned from the learner's
# own weights or from its parent's (their conventions are the learner's).
never=(legal-random flawed r2d2-iql-t1-s1 r2d2-iql-op-t1-s1 r2d2-iql-aux-t1-s1)
make() {  # make ID DIFFICULTY PARTNERS [EXTRA EXCLUDES...]
    local id=$1 difficulty=$2 k=$3
    shift 3
    lh-bench tasks make --difficulty "$difficulty" --partners "$k" --learner "$learner" \
        --exclude "${never[@]}" "$@" --held-out 2 --not-held-out "${never[@]}" --id "$id" \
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
print(" ".join(sorted(ids)))
EOF
)
# shellcheck disable=SC2086
make validation hard 3 $used
