#!/usr/bin/env bash
# Regenerates docs/results/rescue.md, rescue-sensitivity.md and
# rescue-threshold.md and their figures from nothing: builds, runs the
# sweeps over zenoh (every session is env-server + recorder + agents as
# processes, via the launcher), then draws the reports from the recordings.
#
#   bash scripts/reproduce-rescue.sh            # everything (about 30 min here)
#   RUNS=/tmp/runs bash scripts/reproduce-rescue.sh
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${RUNS:-runs}
cargo build --release --workspace
bin=target/release

# The main result: 21 empathy levels × 2000 episodes, one sweep per root
# seed (each sweep is the timed "whole sweep" of issue 3).
main=()
for seed in 1 2 3; do
    out="$runs/rescue-seed$seed"
    rm -rf "$out"
    $bin/env-server sweep --engine zenoh scenarios/rescue-empathic.toml \
        --param 'slots.0.agent.empathy=0:1:0.05' --seeds "$seed" --jobs 3 --out "$out"
    main+=(--sweep "$out")
done
$bin/recorder report rescue "${main[@]}" --out docs/results --name rescue \
    --command 'bash scripts/reproduce-rescue.sh' --notes docs/results/rescue-notes.md

# Sensitivity of the [ours] learning parameters at F_e 95 %.
out="$runs/rescue-sensitivity"
rm -rf "$out"
$bin/env-server sweep --engine zenoh scenarios/rescue-empathic.toml \
    --param 'slots.0.agent.snn.decision.learning_rate=2.5e-4,5e-4,1e-3,2e-3' \
    --param 'slots.0.agent.snn.decision.noise=0.06,0.12' --seeds 1,2,3 --jobs 3 --out "$out"
$bin/recorder report rescue --sweep "$out" --out docs/results --name rescue-sensitivity \
    --title 'Rescue: sensitivity of the learning rate and the exploration noise (F_e 95 %)' \
    --command 'bash scripts/reproduce-rescue.sh'

# The felt threshold between E− and D (vta.felt_threshold, 0.25 by default)
# at 0 (the paper's D), 0.2, 0.3 and 0.4.
out="$runs/rescue-threshold"
rm -rf "$out"
$bin/env-server sweep --engine zenoh scenarios/rescue-empathic.toml \
    --param 'slots.0.agent.empathy=0:1:0.05' \
    --param 'slots.0.agent.snn.vta.felt_threshold=0.0,0.2,0.3,0.4' --seeds 1,2,3 --jobs 3 --out "$out"
$bin/recorder report rescue --sweep "$out" --out docs/results --name rescue-threshold \
    --title 'Rescue: the felt threshold between E− and D at 0 (the paper), 0.2, 0.3 and 0.4 (the default 0.25 is rescue.md)' \
    --command 'bash scripts/reproduce-rescue.sh'
