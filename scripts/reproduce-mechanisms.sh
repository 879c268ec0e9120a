#!/usr/bin/env bash
# Regenerates docs/results/snowdrift-mechanisms.md from nothing: every
# variant of the snowdrift model tried while choosing among the mechanisms
# the paper leaves open, each a sweep of three players at one empathy level
# (100, 75, 50, 25, 0 %), 1000 episodes of 100 steps, root seeds 1-5, on the
# in-process engine; then the chosen default on settings it was not chosen
# on (seeds 6-10, the 5x5 and 3x3 views, 2 and 4 players, 6x6 and 10x10
# grids).
#
# Every variant spells out the world rules and the brain parameters it
# varies (mood rule, mood ticks, the remover's reward, vta.felt_threshold,
# the memories in the partial views), so the page does not move when a
# default does. Only the default's sweep
# re-runs a session over zenoh (--check 1); the rest are exploration
# (--check 0), and their sweep records say so. The twin holds the first
# $CHECK_EPISODES (default 100) task episodes of its session, run again
# in-process and over zenoh and diffed, as in reproduce-all.sh: a whole
# 100 000-tick session over zenoh was a minute of this page's wall time
# (CHECK_EPISODES=0 checks the whole session, as before).
#
#   bash scripts/reproduce-mechanisms.sh       # about 17 minutes on 2 cores
#   RUNS=/tmp/mech JOBS=2 bash scripts/reproduce-mechanisms.sh
#   REPORT_ONLY=1 bash scripts/reproduce-mechanisms.sh   # redraw the page from the runs already there
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${RUNS:-runs/mechanisms}
jobs=${JOBS:-$(nproc)}
cargo build --release --workspace
bin=target/release
levels=1.0,0.75,0.5,0.25,0.0
seeds=1,2,3,4,5
check_episodes=${CHECK_EPISODES:-100}
if [ "$check_episodes" != 0 ]; then
    export EMPATHY_CHECK_EPISODES=$check_episodes
fi
started=$(date +%s)
variants=()

# variant LABEL NAME CHECK ARGS...: one sweep of homogeneous groups.
variant() {
    local label=$1 name=$2 check=$3
    shift 3
    local out="$runs/$name"
    variants+=(--variant "$label=$out")
    [ -n "${REPORT_ONLY:-}" ] && return
    rm -rf "$out"
    "$bin/env-server" sweep scenarios/snowdrift.toml \
        --param "slots.0.agent.empathy=$levels" \
        --set 'slots.1.agent.empathy={empathy}' --set 'slots.2.agent.empathy={empathy}' \
        --seeds "${SEEDS:-$seeds}" --engine local --jobs "$jobs" --check "$check" --out "$out" "$@"
}
# brain TOML: the same spiking-brain parameters for the three players.
brain() {
    local i
    for i in 0 1 2; do printf -- '--set\nslots.%s.agent.snn=%s\n' "$i" "$1"; done
}
rule5=(--set snowdrift.crowded_above=5 --set snowdrift.mood_ticks=3)
rule0=(--set snowdrift.crowded_above=0 --set snowdrift.mood_ticks=3)
persist=(--set snowdrift.crowded_above=0 --set snowdrift.mood_ticks=100)
paid=(--set snowdrift.remover_rewarded=true)
unpaid=(--set snowdrift.remover_rewarded=false)
b() { mapfile -t B < <(brain "$1"); }

# ---- the world's rules, the paper's D (no felt threshold) --------------------
b '{ vta = { felt_threshold = 0.0 } }'
variant 'spec rule (negative while > 5 remain), remover +2' rule5-paid 0 "${rule5[@]}" "${paid[@]}" "${B[@]}"
variant 'rule 0 (negative while any remain), remover +2' rule0-paid 0 "${rule0[@]}" "${paid[@]}" "${B[@]}"
variant '(a) moods persist to the next removal, remover +2' persist-paid 0 "${persist[@]}" "${paid[@]}" "${B[@]}"
variant 'spec rule, remover −4' rule5-unpaid 0 "${rule5[@]}" "${unpaid[@]}" "${B[@]}"
variant 'rule 0, remover −4' rule0-unpaid 0 "${rule0[@]}" "${unpaid[@]}" "${B[@]}"
variant '(a) moods persist, remover −4' persist-unpaid 0 "${persist[@]}" "${unpaid[@]}" "${B[@]}"

# ---- (b) how empathic dopamine competes with the agent's own reward ----------
for t in 0.2 0.25 0.3 0.4 0.5; do
    b "{ vta = { felt_threshold = $t } }"
    variant "(b) felt threshold $t, rule 0, remover −4$([ $t = 0.25 ] && echo ' (the default)')" "rule0-unpaid-felt$t" \
        "$([ $t = 0.25 ] && echo 1 || echo 0)" "${rule0[@]}" "${unpaid[@]}" "${B[@]}"
done
for t in 0.25 0.4; do
    b "{ vta = { felt_threshold = $t } }"
    variant "(b) felt threshold $t, rule 0, remover +2" "rule0-paid-felt$t" 0 "${rule0[@]}" "${paid[@]}" "${B[@]}"
done
b '{ vta = { felt_threshold = 0.25 } }'
variant '(a)+(b) felt threshold 0.25, moods persist, remover −4' persist-unpaid-felt0.25 0 "${persist[@]}" "${unpaid[@]}" "${B[@]}"
variant '(b) felt threshold 0.25, spec rule, remover −4' rule5-unpaid-felt0.25 0 "${rule5[@]}" "${unpaid[@]}" "${B[@]}"
for g in 0.3 0.5; do
    b "{ vta = { felt_threshold = 0.0 }, empathy = { gate_da = true, o_emp_threshold = $g } }"
    variant "(b) DA gated by O_emp ≥ $g, rule 0, remover −4" "rule0-unpaid-gate$g" 0 "${rule0[@]}" "${unpaid[@]}" "${B[@]}"
done

# ---- (e) and more: learning rules ---------------------------------------------
b '{ vta = { felt_threshold = 0.0 }, decision = { reward_baseline = 0.05 } }'
variant '(e) R − R̄ (rate 0.05), rule 0, remover +2' rule0-paid-baseline 0 "${rule0[@]}" "${paid[@]}" "${B[@]}"
b '{ vta = { felt_threshold = 0.25 }, decision = { reward_baseline = 0.05 } }'
variant '(e) R − R̄ (rate 0.05), felt threshold 0.25, rule 0, remover +2' rule0-paid-felt0.25-baseline 0 \
    "${rule0[@]}" "${paid[@]}" "${B[@]}"
b '{ vta = { felt_threshold = 0.25 }, decision = { noise = 0.4 } }'
variant '(e) exploration noise 0.4, felt threshold 0.25, rule 0, remover +2' rule0-paid-felt0.25-noise0.4 0 \
    "${rule0[@]}" "${paid[@]}" "${B[@]}"
b '{ vta = { felt_threshold = 0.25 }, empathy = { feel_own_mood = true } }'
variant 'a player feels its own mood, felt threshold 0.25, rule 0, remover −4' rule0-unpaid-own 0 "${rule0[@]}" "${unpaid[@]}" "${B[@]}"

# ---- (c), (d) partial views: what the window hides, what a player remembers ---
# The two memories act only while nothing is in view (no one, no drift), so
# they change nothing in the full view above; here each is spelled out.
mem() { b "{ vta = { felt_threshold = 0.25 }, empathy = { distress_memory_ticks = $1 }, decision = { memory_ticks = $2 } }"; }
for w in 5 3; do
    view=(--set "snowdrift.window=$w")
    mem 100 10
    variant "default, ${w}×${w}: distress remembered until someone is seen, drifts 10 steps" "default-window$w" 0 \
        "${rule0[@]}" "${unpaid[@]}" "${B[@]}" "${view[@]}"
    mem 0 0
    variant "(d) ${w}×${w}, no memory: out of view is unseen" "window$w-no-memory" 0 \
        "${rule0[@]}" "${unpaid[@]}" "${B[@]}" "${view[@]}"
    mem 100 0
    variant "(d) ${w}×${w}, the distress remembered, no drift memory" "window$w-distress-memory" 0 \
        "${rule0[@]}" "${unpaid[@]}" "${B[@]}" "${view[@]}"
    mem 0 10
    variant "(d) ${w}×${w}, the last drift remembered 10 steps, no distress memory" "window$w-drift-memory" 0 \
        "${rule0[@]}" "${unpaid[@]}" "${B[@]}" "${view[@]}"
    mem 100 10
    variant "(c) ${w}×${w}, default memories, the window hides only the others" "window$w-drifts-seen" 0 \
        "${rule0[@]}" "${unpaid[@]}" "${B[@]}" "${view[@]}" --set snowdrift.window_hides_drifts=false
done

# ---- the default on settings it was not chosen on -----------------------------
b '{ vta = { felt_threshold = 0.25 } }'
SEEDS=6,7,8,9,10 variant 'default, seeds 6-10' default-seeds6-10 0 "${rule0[@]}" "${unpaid[@]}" "${B[@]}"
for g in 6 10; do
    variant "default, ${g}×${g} grid" "default-grid$g" 0 "${rule0[@]}" "${unpaid[@]}" "${B[@]}" \
        --set "snowdrift.grid={ w = $g, h = $g }"
done
# Two and four players: the default manifest with a slot less or more.
two="$runs/snowdrift-2.toml"
four="$runs/snowdrift-4.toml"
mkdir -p "$runs"
awk '/^\[\[slots\]\]/{n++} n<3' scenarios/snowdrift.toml >"$two"
{ cat scenarios/snowdrift.toml; printf '\n[[slots]]\nname = "p4"\nrole = "player"\nagent = { kind = "empathic", empathy = 1.0 }\n'; } >"$four"
for n in 2 4; do
    m="$runs/snowdrift-$n.toml"
    out="$runs/default-players$n"
    variants+=(--variant "default, $n players=$out")
    [ -n "${REPORT_ONLY:-}" ] && continue
    rm -rf "$out"
    args=()
    for ((i = 1; i < n; i++)); do args+=(--set "slots.$i.agent.empathy={empathy}"); done
    for ((i = 0; i < n; i++)); do args+=(--set "slots.$i.agent.snn={ vta = { felt_threshold = 0.25 } }"); done
    "$bin/env-server" sweep "$m" --param "slots.0.agent.empathy=$levels" "${args[@]}" \
        "${rule0[@]}" "${unpaid[@]}" --seeds "$seeds" --engine local --jobs "$jobs" --check 0 --out "$out"
done

page=docs/results/snowdrift-mechanisms.md
# Redrawing keeps the line that says how long the sweeps took.
timing=$(grep -m1 '^_Regenerated by' "$page" 2>/dev/null || true)
"$bin/recorder" report mechanisms "${variants[@]}" --out docs/results --name snowdrift-mechanisms \
    --command 'bash scripts/reproduce-mechanisms.sh' --notes docs/results/snowdrift-mechanisms-notes.md
elapsed=$(($(date +%s) - started))
if [ -n "${REPORT_ONLY:-}" ]; then
    [ -n "$timing" ] && sed -i "2a $timing\n" "$page"
    echo "reproduce-mechanisms: $page redrawn from $runs"
    exit 0
fi
sed -i "2a _Regenerated by \`bash scripts/reproduce-mechanisms.sh\` in $((elapsed / 60)) min $((elapsed % 60)) s of wall time on $(nproc) cores (build excluded), $(date -u +%Y-%m-%d)._\n" \
    "$page"
echo "reproduce-mechanisms: $page in $((elapsed / 60)) min $((elapsed % 60)) s"
