#!/usr/bin/env bash
# Regenerates every results page in docs/results and every figure from
# nothing, on the in-process engine: rescue (with its sensitivity and
# threshold pages), deception, snowdrift and the RL baselines here, and the
# pages of every world script that asks to be run (resonance, cleanup). Every sweep
# re-runs one of its sessions over zenoh (env-server, recorder and agents as
# processes) and diffs the two recordings; any mismatch stops the script.
#
# Root seeds 1-5 everywhere (and 6-10 for rescue's check on other seeds), except the sessions with RL learners (the
# baselines' methods and their mixed world), which use seeds 1-3: each of
# them trains three deep Q-networks for 100 000 steps, and five seeds of all
# four methods would not fit the 15-minute budget.
#
#   bash scripts/reproduce-all.sh               # everything
#   RUNS=/tmp/runs JOBS=2 bash scripts/reproduce-all.sh
#
# Each sweep's twin holds the first $CHECK_EPISODES (default 100) task
# episodes of its session, run again in-process and over zenoh and diffed
# (`env-server sweep --check-episodes`): whole-session twins were most of
# the wall time (CHECK_EPISODES=0 checks whole sessions, as before).
#
# The total wall time (build excluded) and the page's own (its sweeps and
# its report) are written at the top of each page and printed at the end.
# The per-topic scripts (reproduce-rescue.sh, ...) regenerate the same pages
# with every session over zenoh, as before.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${RUNS:-runs/all}
jobs=${JOBS:-$(nproc)}
cargo build --release --workspace
bin=target/release
seeds=1,2,3,4,5
rl_seeds=1,2,3
levels=1.0,0.75,0.5,0.25,0.0
check_episodes=${CHECK_EPISODES:-100}
if [ "$check_episodes" != 0 ]; then
    export EMPATHY_CHECK_EPISODES=$check_episodes
fi
started=$(date +%s)
# Wall seconds per page: `lap PAGE...` adds the time since the last lap to
# each page named (a world script's pages share its whole time).
declare -A page_secs
last=$started
lap() {
    local now
    now=$(date +%s)
    for p in "$@"; do page_secs[$p]=$((${page_secs[$p]:-0} + now - last)); done
    last=$now
}

# One local sweep into a fresh directory: sweep OUT MANIFEST ARGS...
sweep() {
    local out=$1
    shift
    rm -rf "$out"
    "$bin/env-server" sweep "$@" --engine local --jobs "$jobs" --out "$out"
}
cmd='bash scripts/reproduce-all.sh'

# ---- rescue -----------------------------------------------------------------
sweep "$runs/rescue" scenarios/rescue-empathic.toml \
    --param 'slots.0.agent.empathy=0:1:0.05' --seeds "$seeds"
lap rescue
# The same on five other seeds: the defaults were chosen on seeds 1-5.
sweep "$runs/rescue-seeds6-10" scenarios/rescue-empathic.toml \
    --param 'slots.0.agent.empathy=0:1:0.05' --seeds 6,7,8,9,10
lap rescue-seeds6-10
sweep "$runs/rescue-sensitivity" scenarios/rescue-empathic.toml \
    --param 'slots.0.agent.snn.decision.learning_rate=2.5e-4,5e-4,1e-3,2e-3' \
    --param 'slots.0.agent.snn.decision.noise=0.06,0.12' --seeds "$seeds"
lap rescue-sensitivity
# The felt threshold between E− and D (vta.felt_threshold, 0.25 by default:
# the rescue sweep above) at 0 (the paper's D), 0.2, 0.3 and 0.4.
sweep "$runs/rescue-threshold" scenarios/rescue-empathic.toml \
    --param 'slots.0.agent.empathy=0:1:0.05' \
    --param 'slots.0.agent.snn.vta.felt_threshold=0.0,0.2,0.3,0.4' --seeds "$seeds"
lap rescue-threshold

# ---- deception: train with and without the defence, then test each brain ----
train="$runs/deception-train"
sweep "$train" scenarios/deception-train.toml \
    --param 'slots.0.agent.defence=false,true' --set 'slots.0.save_brain="{out}/{run}.brain"' --seeds "$seeds"
sweep "$runs/deception-test" scenarios/deception-test.toml \
    --param 'slots.0.agent.defence=false,true' \
    --param 'slots.1.agent={ kind = "wanderer" },{ kind = "deceptive", deception = 0.0 },{ kind = "deceptive", deception = 0.1 },{ kind = "deceptive", deception = 0.2 },{ kind = "deceptive", deception = 0.3 },{ kind = "deceptive", deception = 0.4 },{ kind = "deceptive", deception = 0.5 },{ kind = "deceptive", deception = 0.6 },{ kind = "deceptive", deception = 0.7 },{ kind = "deceptive", deception = 0.8 },{ kind = "deceptive", deception = 0.9 }' \
    --set "slots.0.load_brain=\"$train/defence{defence}-seed{seed}.brain\"" --seeds "$seeds"
lap deception

# ---- snowdrift ----------------------------------------------------------------
sweep "$runs/snowdrift-views" scenarios/snowdrift.toml \
    --param "slots.0.agent.empathy=$levels" \
    --set 'slots.1.agent.empathy={empathy}' --set 'slots.2.agent.empathy={empathy}' \
    --param 'snowdrift.window=0,5,3' --seeds "$seeds"
sweep "$runs/snowdrift-mixed" scenarios/snowdrift-mixed.toml \
    --param "slots.0.agent.empathy=$levels" --param "slots.1.agent.empathy=$levels" --seeds "$seeds"
sweep "$runs/snowdrift-kinds" scenarios/snowdrift.toml \
    --param 'slots.0.agent={ kind = "clearer" },{ kind = "random" },{ kind = "baseline" }' \
    --set 'slots.1.agent={agent}' --set 'slots.2.agent={agent}' --seeds "$seeds"
sweep "$runs/snowdrift-deceptive" scenarios/snowdrift.toml \
    --param 'slots.2.agent={ kind = "deceptive", deception = 0.5 },{ kind = "random" }' --seeds "$seeds"
lap snowdrift

# ---- the RL baselines ---------------------------------------------------------
# The proposed model's rows are the snowdrift sweep's full-view sessions of
# three 100 % players: the same sessions the
# baselines' manifest would give (the spiking brain reads neither the
# shared positions, which a full view shows anyway, nor the shared rewards).
sweep "$runs/baselines-methods" scenarios/baselines.toml \
    --param 'slots.0.agent={ kind = "dqn" },{ kind = "empathic-dqn" },{ kind = "inequity-aversion" },{ kind = "inequity-aversion", smoothing = 0.0 },{ kind = "inequity-aversion", alpha = 0.0 },{ kind = "prosocial" }' \
    --set 'slots.1.agent={agent}' --set 'slots.2.agent={agent}' --seeds "$rl_seeds"
# The same methods in the world of the public implementations, which pays a
# remover +6 too (+2 net): the other reading of the paper's rewards.
sweep "$runs/baselines-paid" scenarios/baselines.toml \
    --param 'slots.0.agent={ kind = "dqn" },{ kind = "empathic-dqn" },{ kind = "inequity-aversion" },{ kind = "prosocial" },{ kind = "empathic", empathy = 1.0 }' \
    --set 'slots.1.agent={agent}' --set 'slots.2.agent={agent}' \
    --set 'snowdrift.remover_rewarded=true' --seeds "$rl_seeds"
sweep "$runs/baselines-mix" scenarios/baselines.toml \
    --set 'slots.0.agent={ kind = "empathic", empathy = 1.0 }' \
    --set 'slots.2.agent={ kind = "deceptive", deception = 0.5 }' --seeds "$rl_seeds"
lap baselines

# ---- the worlds' own scripts ----------------------------------------------------
# A world that brings its own script (resonance, cleanup, ...) says so with a
# line `# reproduce-all: pages PAGE...`; it is run here with this script's
# runs directory, jobs and command, and the pages it names are stamped below,
# so adding a world's results touches no line of this file.
world_pages=()
for script in scripts/reproduce-*.sh; do
    line=$(grep -m1 '^# reproduce-all: pages ' "$script" || true)
    [ -n "$line" ] || continue
    echo "== $script"
    CMD="$cmd" RUNS="$runs" JOBS="$jobs" SKIP_BUILD=1 bash "$script"
    read -ra pages <<<"${line#\# reproduce-all: pages }"
    world_pages+=("${pages[@]}")
    lap "${pages[@]}"
done

# ---- the pages ----------------------------------------------------------------
"$bin/recorder" report rescue --sweep "$runs/rescue" --out docs/results --name rescue \
    --command "$cmd" --notes docs/results/rescue-notes.md
lap rescue
"$bin/recorder" report rescue --sweep "$runs/rescue-seeds6-10" --out docs/results --name rescue-seeds6-10 \
    --title 'Rescue: the defaults on root seeds 6-10 (chosen on 1-5)' --command "$cmd"
lap rescue-seeds6-10
"$bin/recorder" report rescue --sweep "$runs/rescue-sensitivity" --out docs/results --name rescue-sensitivity \
    --title 'Rescue: sensitivity of the learning rate and the exploration noise (F_e 95 %)' --command "$cmd"
lap rescue-sensitivity
"$bin/recorder" report rescue --sweep "$runs/rescue-threshold" --out docs/results --name rescue-threshold \
    --title 'Rescue: the felt threshold between E− and D at 0 (the paper), 0.2, 0.3 and 0.4 (the default 0.25 is rescue.md)' --command "$cmd"
lap rescue-threshold
"$bin/recorder" report deception --sweep "$runs/deception-test" --out docs/results --name deception \
    --command "$cmd" --notes docs/results/deception-notes.md
lap deception
"$bin/recorder" report snowdrift --sweep "$runs/snowdrift-views" --sweep "$runs/snowdrift-mixed" \
    --sweep "$runs/snowdrift-kinds" --sweep "$runs/snowdrift-deceptive" \
    --out docs/results --name snowdrift --command "$cmd" --notes docs/results/snowdrift-notes.md
lap snowdrift
"$bin/recorder" report baselines --sweep "$runs/baselines-methods" --sweep "$runs/baselines-paid" --sweep "$runs/baselines-mix" \
    "$runs"/snowdrift-views/empathy1p0-window0-seed*.mcap \
    --out docs/results --name baselines --command "$cmd" --notes docs/results/baselines-notes.md
lap baselines

elapsed=$(($(date +%s) - started))
mmss() { echo "$(($1 / 60)) min $(($1 % 60)) s"; }
twins="twins of the first $check_episodes task episodes"
[ "$check_episodes" != 0 ] || twins="whole-session twins"
echo "reproduce-all: wall time per page (its sweeps, their $twins, and its report):"
for page in rescue rescue-seeds6-10 rescue-sensitivity rescue-threshold deception snowdrift baselines \
    "${world_pages[@]}"; do
    own=${page_secs[$page]:-0}
    note="_Regenerated with every other results page by \`$cmd\` in $(mmss "$elapsed") of wall time on $(nproc) cores (build excluded; $twins), $(date -u +%Y-%m-%d); the sweeps and report behind this page took $(mmss "$own") of it (a world script's pages share its time)._"
    # After the title and its blank line.
    sed -i "2a $note\n" "docs/results/$page.md"
    printf '  %-22s %s\n' "$page" "$(mmss "$own")"
done
echo "reproduce-all: where the time went, per sweep (scripts/sweep-times.py $runs):"
python3 scripts/sweep-times.py "$runs" || true
echo "reproduce-all: every page regenerated in $(mmss "$elapsed")"
