#!/usr/bin/env bash
# run_carry_oracles.sh BIN OUT: as run_carry.sh, with the own and the joint oracle beside the
# direct model (a build of carry-experiment.patch on 58788c4, which has --model
# joint-oracle; the carry applies to the direct model only): "at seed channel d05 d10 o05 o10 j05 j10".
bin=$1; out=$2
run() { "$bin" skill --sea moderate --change-to rough --change-at "$1" --skip 60 --window 60 --duration $(($1+120)) --horizon 0.5,1.0 --model direct,oracle,joint-oracle --seed "$2" --channel roll,yaw,def_transverse,def_mast 2>/dev/null | awk -v at=$1 -v s=$2 '$1=="direct"||$1=="oracle"||$1=="joint-oracle"{v[$1,$2,$3]=$10; c[$2]=1} END{for (k in c) print at, s, k, v["direct",k,"0.5"], v["direct",k,"1"], v["oracle",k,"0.5"], v["oracle",k,"1"], v["joint-oracle",k,"0.5"], v["joint-oracle",k,"1"]}'; }
export -f run; export bin
for at in 200 250; do for s in $(seq 1 48); do echo "$at $s"; done; done | xargs -P 2 -L 1 bash -c 'run "$@"' _ | sort -k3,3 -k1n -k2n > "$out"
