#!/usr/bin/env bash
# Regenerates docs/results/mechanisms-round-three.md (issue 30, fidelity
# round three) from nothing: every mechanism tried for what the paper says
# a quarter of empathy does, each measured in both worlds on root seeds 1-5
# in-process:
#
# - snowdrift: homogeneous groups of three at 100, 75, 50, 25 and 0 %, in
#   the full and the 5x5 view, 1000 episodes of 100 steps;
# - rescue: the helper at F_e 0-100 % in steps of 5, 2000 episodes.
#
# The mechanisms (each a brain parameter, off by default; see docs/brain.md):
# a soft threshold between E− and D (vta.felt_softness), a graded coupling
# without a threshold (vta.felt_exponent), exploration that never reaches
# zero (decision.explore_floor); for the partial views a cue of a partner
# at least as near the drift (decision.partner_cue) or of a partner's
# recent clearing (decision.partner_clear_ticks); for where rescue's
# altruism starts, the trace's decay per step (decision.step_decay). Then
# the candidate (CANDIDATE, a brain TOML)
# on what it was not chosen on: seeds 6-10, a 10x10 grid, four players, the
# mixed matrix and the deception table, each a page of its own beside the
# defaults' (docs/results/round-three-{candidate,default}-{mixed,deception}.md).
#
# Every variant spells out its brain parameters, so the page does not move
# when a default does. These sweeps are exploration (--check 0, and their
# records say so): the defaults are unchanged by this page.
#
# It writes about 37 GB of recordings under RUNS (the rescue runs carry
# their brains' telemetry): delete them once the page is drawn.
#
#   bash scripts/reproduce-fidelity.sh            # about 40 minutes on 2 cores
#   RUNS=/tmp/f3 JOBS=2 bash scripts/reproduce-fidelity.sh
#   REPORT_ONLY=1 bash scripts/reproduce-fidelity.sh   # redraw from the runs already there
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${RUNS:-runs/fidelity}
jobs=${JOBS:-$(nproc)}
[ -n "${SKIP_BUILD:-}" ] || cargo build --release --workspace
bin=target/release
levels=1.0,0.75,0.5,0.25,0.0
seeds=1,2,3,4,5
candidate=${CANDIDATE:-'{ vta = { felt_threshold = 0.25, felt_softness = 0.12 } }'}
started=$(date +%s)
snow=()
rescue=()

# slots N SNN: --set every one of the first N slots' brain to SNN.
slots() {
    local i
    for ((i = 0; i < $1; i++)); do printf -- '--set\nslots.%s.agent.snn=%s\n' "$i" "$2"; done
}

# sweep OUT ARGS...: one exploration sweep into a fresh directory.
sweep() {
    local out=$1
    shift
    [ -n "${REPORT_ONLY:-}" ] && return
    rm -rf "$out"
    "$bin/env-server" sweep "$@" --engine local --jobs "$jobs" --check 0 --out "$out"
}

# variant LABEL NAME SNN [snowdrift]: the brain SNN in both worlds (or in
# snowdrift only, for a mechanism rescue's brain does not read).
variant() {
    local label=$1 name=$2 snn=$3 only=${4:-}
    local s="$runs/$name-snowdrift" r="$runs/$name-rescue"
    mapfile -t three < <(slots 3 "$snn")
    sweep "$s" scenarios/snowdrift.toml --param "slots.0.agent.empathy=$levels" \
        --set 'slots.1.agent.empathy={empathy}' --set 'slots.2.agent.empathy={empathy}' \
        --param 'snowdrift.window=0,5' "${three[@]}" --seeds "${SEEDS:-$seeds}"
    snow+=(--variant "$label=$s")
    [ "$only" = snowdrift ] && return
    sweep "$r" scenarios/rescue-empathic.toml --param 'slots.0.agent.empathy=0:1:0.05' \
        --set "slots.0.agent.snn=$snn" --seeds "${SEEDS:-$seeds}"
    rescue+=(--rescue "$label=$r")
}

variant 'default: hard threshold 0.25' default '{ vta = { felt_threshold = 0.25 } }'
for k in 0.05 0.08 0.1 0.12 0.15; do
    variant "soft threshold 0.25, width $k" "soft$k" "{ vta = { felt_threshold = 0.25, felt_softness = $k } }"
done
for g in 2 3; do
    variant "graded: no threshold, fall = f^$g" "exponent$g" "{ vta = { felt_threshold = 0.0, felt_exponent = $g } }"
done
for e in 0.02 0.05; do
    variant "exploration floor $e, hard threshold 0.25" "floor$e" \
        "{ vta = { felt_threshold = 0.25 }, decision = { explore_floor = $e } }"
done
# Partial views (item 2): a cue of a partner at least as near the drift.
variant 'partner cue, hard threshold 0.25' cue '{ vta = { felt_threshold = 0.25 }, decision = { partner_cue = true } }' snowdrift
variant 'partner cue, soft threshold 0.25, width 0.12' soft0.12-cue \
    '{ vta = { felt_threshold = 0.25, felt_softness = 0.12 }, decision = { partner_cue = true } }' snowdrift
# ... or a cue of a partner's recent clearing: a drift in view vanished under
# someone else within K ticks (decision.partner_clear_ticks).
for k in 3 10; do
    variant "clearing cue $k ticks, hard threshold 0.25" "clear$k" \
        "{ vta = { felt_threshold = 0.25 }, decision = { partner_clear_ticks = $k } }" snowdrift
done
# Where altruism starts (item 3): the trace's weighting of a detour's cost
# against the relief at its end, λ per step (decision.step_decay, 0.9).
for l in 0.7 0.8 0.95; do
    variant "trace λ = $l, hard threshold 0.25" "trace$l" \
        "{ vta = { felt_threshold = 0.25 }, decision = { step_decay = $l } }"
done

# ---- the candidate on settings it was not chosen on ---------------------------
SEEDS=6,7,8,9,10 variant 'candidate, seeds 6-10' candidate-seeds6-10 "$candidate"
SEEDS=6,7,8,9,10 variant 'default, seeds 6-10' default-seeds6-10 '{ vta = { felt_threshold = 0.25 } }'
for who in default candidate; do
    snn=$candidate
    [ $who = default ] && snn='{ vta = { felt_threshold = 0.25 } }'
    mapfile -t three < <(slots 3 "$snn")
    out="$runs/$who-grid10"
    sweep "$out" scenarios/snowdrift.toml --param "slots.0.agent.empathy=$levels" \
        --set 'slots.1.agent.empathy={empathy}' --set 'slots.2.agent.empathy={empathy}' \
        --set 'snowdrift.grid={ w = 10, h = 10 }' "${three[@]}" --seeds "$seeds"
    snow+=(--variant "$who, 10×10 grid=$out")
    four="$runs/snowdrift-4.toml"
    mkdir -p "$runs"
    { cat scenarios/snowdrift.toml; printf '\n[[slots]]\nname = "p4"\nrole = "player"\nagent = { kind = "empathic", empathy = 1.0 }\n'; } >"$four"
    mapfile -t four_slots < <(slots 4 "$snn")
    out="$runs/$who-players4"
    sweep "$out" "$four" --param "slots.0.agent.empathy=$levels" \
        --set 'slots.1.agent.empathy={empathy}' --set 'slots.2.agent.empathy={empathy}' --set 'slots.3.agent.empathy={empathy}' \
        "${four_slots[@]}" --seeds "$seeds"
    snow+=(--variant "$who, 4 players=$out")
    # The mixed matrix and the deception table, as their own pages draw them.
    mapfile -t two < <(slots 2 "$snn")
    sweep "$runs/$who-mixed" scenarios/snowdrift-mixed.toml \
        --param "slots.0.agent.empathy=$levels" --param "slots.1.agent.empathy=$levels" "${two[@]}" --seeds "$seeds"
    train="$runs/$who-deception-train"
    sweep "$train" scenarios/deception-train.toml --param 'slots.0.agent.defence=false,true' \
        --set 'slots.0.save_brain="{out}/{run}.brain"' --set "slots.0.agent.snn=$snn" --seeds "$seeds"
    sweep "$runs/$who-deception-test" scenarios/deception-test.toml --param 'slots.0.agent.defence=false,true' \
        --param 'slots.1.agent={ kind = "wanderer" },{ kind = "deceptive", deception = 0.0 },{ kind = "deceptive", deception = 0.1 },{ kind = "deceptive", deception = 0.2 },{ kind = "deceptive", deception = 0.3 },{ kind = "deceptive", deception = 0.4 },{ kind = "deceptive", deception = 0.5 },{ kind = "deceptive", deception = 0.6 },{ kind = "deceptive", deception = 0.7 },{ kind = "deceptive", deception = 0.8 },{ kind = "deceptive", deception = 0.9 }' \
        --set "slots.0.load_brain=\"$train/defence{defence}-seed{seed}.brain\"" --set "slots.0.agent.snn=$snn" --seeds "$seeds"
done

cmd='bash scripts/reproduce-fidelity.sh'
for who in default candidate; do
    "$bin/recorder" report snowdrift --sweep "$runs/$who-mixed" --out docs/results --name "round-three-$who-mixed" \
        --title "Snowdrift, the mixed matrix: the $who brain of fidelity round three" --command "$cmd"
    "$bin/recorder" report deception --sweep "$runs/$who-deception-test" --out docs/results --name "round-three-$who-deception" \
        --title "Deception: the $who brain of fidelity round three" --command "$cmd"
done
page=docs/results/mechanisms-round-three.md
timing=$(grep -m1 '^_Regenerated by' "$page" 2>/dev/null || true)
"$bin/recorder" report mechanisms "${snow[@]}" "${rescue[@]}" --out docs/results --name mechanisms-round-three \
    --title 'Fidelity, round three: what a quarter of empathy does, in both worlds (issue 30)' \
    --command "$cmd" --notes docs/results/mechanisms-round-three-notes.md
elapsed=$(($(date +%s) - started))
if [ -n "${REPORT_ONLY:-}" ]; then
    [ -n "$timing" ] && sed -i "2a $timing\n" "$page"
    echo "reproduce-fidelity: $page redrawn from $runs"
    exit 0
fi
sed -i "2a _Regenerated by \`$cmd\` in $((elapsed / 60)) min $((elapsed % 60)) s of wall time on $(nproc) cores (build excluded), $(date -u +%Y-%m-%d)._\n" "$page"
echo "reproduce-fidelity: $page in $((elapsed / 60)) min $((elapsed % 60)) s"
