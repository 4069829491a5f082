#!/usr/bin/env bash
# The main job on the embedded default: simulated robots with a virtual subject strapped in.
# Until the studies land, it runs short sessions and prints readable summaries.
set -euo pipefail
build=${1:-build}
cli="$build/bin/armrehab"
echo "== Models =="
"$cli" model check | grep -E '^\S|nq='
echo
echo "== EMU, transparent, subject attached at the wrist splint =="
"$cli" run --robot emu --controller transparent --duration 5 --text
echo
echo "== ABLE, transparent, subject strapped in at two cuffs =="
"$cli" run --robot able --controller transparent --duration 5 --text
echo
echo "== ABLE, joint impedance, runaway controller injected at 2 s =="
"$cli" run --robot able --controller joint_impedance --duration 3 --fault runaway@2 --text
