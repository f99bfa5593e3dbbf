#!/usr/bin/env bash
# Strong scaling of one render split into K shards on this machine (issue 17):
# K processes rendering [i*N/K, (i+1)*N/K) at once, wall time until all are
# done, then the merge; and the merge time of a 4K film's shards.
#   scripts/farm/bench-scaling.sh [SCENE] [SPP] [SIZE]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
scene=${1:-$root/scenes/explosion-scatter-thin.json}; spp=${2:-32}; size=${3:-128}
ember=$root/build/ember
out=$(mktemp -d)
now() { date +%s.%N; }
for k in 1 2 4; do
  t0=$(now)
  for i in $(seq 0 $((k - 1))); do
    "$ember" render "$scene" --width "$size" --height "$size" --samples $((i * spp / k)):$(((i + 1) * spp / k)) \
      -o "$out/k$k-$i.exr" --quiet --no-preview --cache off &
  done
  wait
  t1=$(now)
  "$ember" merge "$out"/k$k-*.exr -o "$out/k$k.exr" --spp "$spp" --quiet --no-preview
  t2=$(now)
  printf "K=%d: renders %.2f s, merge %.2f s\n" "$k" "$(awk "BEGIN{print $t1 - $t0}")" "$(awk "BEGIN{print $t2 - $t1}")"
done
"$ember" compare "$out/k1.exr" "$out/k4.exr" | grep -i "max abs"
# A 4K film: 4 shards of 1 spp of the default scene, then their merge.
for i in 0 1 2 3; do
  "$ember" render "$root/scenes/explosion.json" --width 3840 --height 2160 --samples $i:$((i + 1)) -o "$out/4k-$i.exr" \
    --quiet --no-preview --cache off
done
t0=$(now)
"$ember" merge "$out"/4k-*.exr -o "$out/4k.exr" --quiet --no-preview
t1=$(now)
printf "4K merge of 4 shards (%s of film states each): %.2f s\n" "$(du -h "$out/4k-0.exr.film" | cut -f1)" "$(awk "BEGIN{print $t1 - $t0}")"
rm -rf "$out"
