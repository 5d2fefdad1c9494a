#!/usr/bin/env bash
# run_carry.sh BIN OUT: the adaptation table's 96 runs (moderate -> rough at 200 and 250 s,
# seeds 1-48, scored 60-120 s after the change), channels roll, yaw, def_transverse and
# def_mast, the direct model only; one line "at seed channel r05 r10" per channel and run.
# BIN is a build with carry-experiment.patch applied; SWELLCAST_CARRY selects the carried
# channels (see README.md). ~8 min on 2 cores.
bin=$1; out=$2
run() { "$bin" skill --sea moderate --change-to rough --change-at "$1" --skip 60 --window 60 --duration $(($1+120)) --horizon 0.5,1.0 --model direct --seed "$2" --channel roll,yaw,def_transverse,def_mast 2>/dev/null | awk -v at=$1 -v s=$2 '$1=="direct"{v[$2,$3]=$10; c[$2]=1} END{for (k in c) print at, s, k, v[k,"0.5"], v[k,"1"]}'; }
export -f run; export bin
for at in 200 250; do for s in $(seq 1 48); do echo "$at $s"; done; done | xargs -P 2 -L 1 bash -c 'run "$@"' _ | sort -k3,3 -k1n -k2n > "$out"
