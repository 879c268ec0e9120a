#!/usr/bin/env bash
# Regenerates docs/results/baselines.md and its figures from nothing: the
# snowdrift game over zenoh through the launcher (every player its own
# process), 1000 episodes x 100 steps per session, root seeds 1-3, three
# players of one method each — dqn, empathic-dqn, inequity aversion in three
# variants (Hughes et al.'s α 5, β 0.05 over smoothed rewards; the same over
# instantaneous rewards; α 0, β 0.05 over the smoothed trace), prosocial,
# and the empathic spiking brain (100 %) — in the default world
# (scenarios/baselines.toml: the remover unpaid), and the RL methods again
# in the world that pays the remover +2 net (the public implementations);
# then a mixed world: an empathic spiking player, a DQN and a deceptive one,
# seeds 1-2.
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
    --param 'slots.0.agent={ kind = "dqn" },{ kind = "empathic-dqn" },{ kind = "inequity-aversion" },{ kind = "inequity-aversion", smoothing = 0.0 },{ kind = "inequity-aversion", alpha = 0.0 },{ kind = "prosocial" },{ kind = "empathic", empathy = 1.0 }' \
    --set 'slots.1.agent={agent}' --set 'slots.2.agent={agent}' \
    --seeds 1,2,3 --jobs "$jobs" --out "$methods"

variant="$runs/baselines-paid"
rm -rf "$variant"
$bin/env-server sweep --engine zenoh scenarios/baselines.toml \
    --param 'slots.0.agent={ kind = "dqn" },{ kind = "empathic-dqn" },{ kind = "inequity-aversion" },{ kind = "prosocial" },{ kind = "empathic", empathy = 1.0 }' \
    --set 'slots.1.agent={agent}' --set 'slots.2.agent={agent}' \
    --set 'snowdrift.remover_rewarded=true' \
    --seeds 1,2,3 --jobs "$jobs" --out "$variant"

mix="$runs/baselines-mix"
rm -rf "$mix"
$bin/env-server sweep --engine zenoh scenarios/baselines.toml \
    --set 'slots.0.agent={ kind = "empathic", empathy = 1.0 }' \
    --set 'slots.2.agent={ kind = "deceptive", deception = 0.5 }' \
    --seeds 1,2 --jobs "$jobs" --out "$mix"

$bin/recorder report baselines --sweep "$methods" --sweep "$variant" --sweep "$mix" \
    --out docs/results --name baselines \
    --command 'bash scripts/reproduce-baselines.sh' --notes docs/results/baselines-notes.md
