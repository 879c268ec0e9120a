#!/usr/bin/env bash
# Regenerates docs/results/deception.md and its figures from nothing:
# trains the helper (F_e 95 %) with and without the defence for five seeds,
# then tests each trained brain against a deceptive wanderer (P = 0, 0.1,
# ..., 0.9) and an honest one, 10 trials of at most 100 steps each; every
# session runs over zenoh through the launcher.
#
#   bash scripts/reproduce-deception.sh        # about 10 min here
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${RUNS:-runs}
cargo build --release --workspace
bin=target/release
seeds=1,2,3,4,5

train="$runs/deception-train"
rm -rf "$train"
$bin/env-server sweep --engine zenoh scenarios/deception-train.toml \
    --param 'slots.0.agent.defence=false,true' --set 'slots.0.save_brain="{out}/{run}.brain"' \
    --seeds "$seeds" --jobs 3 --out "$train"

test="$runs/deception-test"
rm -rf "$test"
$bin/env-server sweep --engine zenoh scenarios/deception-test.toml \
    --param 'slots.0.agent.defence=false,true' \
    --param 'slots.1.agent={ kind = "wanderer" },{ kind = "deceptive", deception = 0.0 },{ kind = "deceptive", deception = 0.1 },{ kind = "deceptive", deception = 0.2 },{ kind = "deceptive", deception = 0.3 },{ kind = "deceptive", deception = 0.4 },{ kind = "deceptive", deception = 0.5 },{ kind = "deceptive", deception = 0.6 },{ kind = "deceptive", deception = 0.7 },{ kind = "deceptive", deception = 0.8 },{ kind = "deceptive", deception = 0.9 }' \
    --set "slots.0.load_brain=\"$train/defence{defence}-seed{seed}.brain\"" \
    --seeds "$seeds" --jobs 3 --out "$test"

$bin/recorder report deception --sweep "$test" --out docs/results --name deception \
    --command 'bash scripts/reproduce-deception.sh' --notes docs/results/deception-notes.md
