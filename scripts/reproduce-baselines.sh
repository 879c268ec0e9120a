#!/usr/bin/env bash
# Regenerates docs/results/baselines.md and its figures from nothing: the
# snowdrift game over zenoh through the launcher (every player its own
# process), 1000 episodes x 100 steps per session, root seeds 1-3, three
# players of one method each — dqn, empathic-dqn, inequity-aversion,
# prosocial, and the empathic spiking brain (100 %) — under the spec's mood
# rule (negative while more than 5 drifts remain); the spiking brain, the
# only kind that reads moods, also under our variant (negative while any
# drift remains); then a mixed world: an empathic spiking player, a DQN and
# a deceptive one, seeds 1-2.
#
#   bash scripts/reproduce-baselines.sh        # about 40 minutes here
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${RUNS:-runs}
jobs=${JOBS:-3}
cargo build --release --workspace
bin=target/release

methods="$runs/baselines-methods"
rm -rf "$methods"
$bin/env-server sweep --engine zenoh scenarios/baselines.toml \
    --param 'slots.0.agent={ kind = "dqn" },{ kind = "empathic-dqn" },{ kind = "inequity-aversion" },{ kind = "prosocial" },{ kind = "empathic", empathy = 1.0 }' \
    --set 'slots.1.agent={agent}' --set 'slots.2.agent={agent}' \
    --set 'snowdrift.crowded_above=5' \
    --seeds 1,2,3 --jobs "$jobs" --out "$methods"

variant="$runs/baselines-variant"
rm -rf "$variant"
$bin/env-server sweep --engine zenoh scenarios/baselines.toml \
    --param 'snowdrift.crowded_above=0' \
    --set 'slots.0.agent={ kind = "empathic", empathy = 1.0 }' \
    --set 'slots.1.agent={ kind = "empathic", empathy = 1.0 }' \
    --set 'slots.2.agent={ kind = "empathic", empathy = 1.0 }' \
    --seeds 1,2,3 --jobs "$jobs" --out "$variant"

mix="$runs/baselines-mix"
rm -rf "$mix"
$bin/env-server sweep --engine zenoh scenarios/baselines.toml \
    --set 'slots.0.agent={ kind = "empathic", empathy = 1.0 }' \
    --set 'slots.2.agent={ kind = "deceptive", deception = 0.5 }' \
    --set 'snowdrift.crowded_above=0' \
    --seeds 1,2 --jobs "$jobs" --out "$mix"

$bin/recorder report baselines --sweep "$methods" --sweep "$variant" --sweep "$mix" \
    --out docs/results --name baselines \
    --command 'bash scripts/reproduce-baselines.sh' --notes docs/results/baselines-notes.md
