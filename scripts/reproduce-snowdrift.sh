#!/usr/bin/env bash
# Regenerates docs/results/snowdrift.md and its figures from nothing: the
# Markov Snowdrift Game over zenoh through the launcher (every player its
# own process), 1000 episodes x 100 steps per session.
#  1. three players of one empathy level (100, 75, 50, 25, 0 %) in the full,
#     5x5 and 3x3 views, the default world (scenarios/snowdrift.toml; its
#     variants are docs/results/snowdrift-mechanisms.md), seeds 1-2;
#  2. the mixed-empathy matrix: two players, 5 x 5 levels, seeds 1-2;
#  3. other kinds, seeds 1-2: three scripted clearers,
#     three random players, three baseline brains; two empathic players with
#     a deceptive or a random one.
#
#   bash scripts/reproduce-snowdrift.sh        # about an hour here
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${RUNS:-runs}
jobs=${JOBS:-3}
cargo build --release --workspace
bin=target/release
levels=1.0,0.75,0.5,0.25,0.0

views="$runs/snowdrift-views"
rm -rf "$views"
$bin/env-server sweep --engine zenoh scenarios/snowdrift.toml \
    --param "slots.0.agent.empathy=$levels" \
    --set 'slots.1.agent.empathy={empathy}' --set 'slots.2.agent.empathy={empathy}' \
    --param 'snowdrift.window=0,5,3'\
    --seeds 1,2 --jobs "$jobs" --out "$views"

mixed="$runs/snowdrift-mixed"
rm -rf "$mixed" "$mixed-seed2"
$bin/env-server sweep --engine zenoh scenarios/snowdrift-mixed.toml \
    --param "slots.0.agent.empathy=$levels" --param "slots.1.agent.empathy=$levels" \
    --seeds 1 --jobs "$jobs" --out "$mixed"
# its second seed, in a directory of its own (as it was first run)
$bin/env-server sweep --engine zenoh scenarios/snowdrift-mixed.toml \
    --param "slots.0.agent.empathy=$levels" --param "slots.1.agent.empathy=$levels" \
    --seeds 2 --jobs "$jobs" --out "$mixed-seed2"

kinds="$runs/snowdrift-kinds"
rm -rf "$kinds"
# three of a kind: the scripted clearer (the cooperative bound), random
# players, and the spiking brain without empathy
$bin/env-server sweep --engine zenoh scenarios/snowdrift.toml \
    --param 'slots.0.agent={ kind = "clearer" },{ kind = "random" },{ kind = "baseline" }' \
    --set 'slots.1.agent={agent}' --set 'slots.2.agent={agent}' \
    --seeds 1,2 --jobs "$jobs" --out "$kinds"

mix="$runs/snowdrift-deceptive"
rm -rf "$mix"
# two empathic players (100 %) and a deceptive free-rider, or an honest random one
$bin/env-server sweep --engine zenoh scenarios/snowdrift.toml \
    --param 'slots.2.agent={ kind = "deceptive", deception = 0.5 },{ kind = "random" }' \
    --seeds 1,2 --jobs "$jobs" --out "$mix"

$bin/recorder report snowdrift --sweep "$views" --sweep "$mixed" --sweep "$mixed-seed2" --sweep "$kinds" --sweep "$mix" \
    --out docs/results --name snowdrift \
    --command 'bash scripts/reproduce-snowdrift.sh' --notes docs/results/snowdrift-notes.md
