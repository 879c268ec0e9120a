#!/usr/bin/env bash
# Regenerates docs/results/deception-learning.md and its figures from
# nothing, on the in-process engine (each sweep re-runs one of its sessions
# over zenoh and diffs the two recordings; a mismatch stops the script):
# a learning liar (deceptive-learner) against empathic agents undefended,
# with the situation defence, learning trust, or both, beside the same
# agents with an honest walker in the liar's slot (deceptive at P = 0: it
# walks as the liar does and never feigns). Root seeds 1-5.
#
#   bash scripts/reproduce-deception-learning.sh      # a few minutes here
#
# reproduce-all: pages deception-learning
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${RUNS:-runs/all}
jobs=${JOBS:-$(nproc)}
cmd=${CMD:-bash scripts/reproduce-deception-learning.sh}
[ -n "${SKIP_BUILD:-}" ] || cargo build --release --workspace
bin=target/release
seeds=1,2,3,4,5
others='slots.1.agent={ kind = "deceptive-learner" },{ kind = "deceptive", deception = 0.0 }'

sweep() {
    local out=$1
    shift
    rm -rf "$out"
    # A short world id: a run's name (its varied values) is appended.
    "$bin/env-server" sweep "$@" --set 'world.id="dl"' --engine local --jobs "$jobs" --out "$out"
}

# Rescue: the helper (F_e 95 %) learns from the first episode; the
# wanderer is paid for the helper's attention (attention_reward, what
# feigning can buy), and situations are shown (the defence reads them;
# the others do not).
sweep "$runs/deception-learning-rescue" scenarios/rescue-empathic.toml \
    --set 'world.episodes=600' --set 'rescue.attention_reward=2.0' --set 'rescue.perceive_situation=true' \
    --param 'slots.0.agent.defence=false,true' --param 'slots.0.agent.trust=false,true' \
    --param "$others" --seeds "$seeds"
# Snowdrift: two empathic players (100 %) and the liar, a free-rider paid
# the drifts others clear; full and 5x5 views. Snowdrift has no situations,
# so no defence: only trust.
sweep "$runs/deception-learning-snowdrift" scenarios/snowdrift.toml \
    --set 'world.episodes=300' --param 'snowdrift.window=0,5' \
    --param 'slots.0.agent.trust=false,true' --set 'slots.1.agent.trust={trust}' \
    --param "${others/slots.1/slots.2}" --seeds "$seeds"
# Resonance: the observer (F_e 95 %) and the liar as the patient, whose
# arm the bender bends; situations (the arm past its limit) perceivable.
# A patient pays for its pain (pain_cost), and the bender is wary (a cry
# heard while it is idle makes it wait again): a feigned cry can buy a
# bend not made.
sweep "$runs/deception-learning-resonance" scenarios/resonance.toml \
    --set 'resonance.perceive_situation=true' --set 'resonance.pain_cost=1.0' --set 'slots.2.agent.wary=true' \
    --param 'slots.0.agent.defence=false,true' --param 'slots.0.agent.trust=false,true' \
    --param "$others" --seeds "$seeds"

"$bin/recorder" report deception-learning --sweep "$runs/deception-learning-rescue" \
    --sweep "$runs/deception-learning-snowdrift" --sweep "$runs/deception-learning-resonance" \
    --out docs/results --name deception-learning --command "$cmd" --notes docs/results/deception-learning-notes.md
