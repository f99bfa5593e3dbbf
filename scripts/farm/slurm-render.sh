#!/usr/bin/env bash
# One render across a Slurm cluster (issue 17): a job array whose task i
# renders the global sample range [i*N/K, (i+1)*N/K) into DIR/shard-i.exr
# (`ember render --samples A:B`), and a merge job that runs once every task
# succeeded (--dependency=afterok) and writes DIR/OUT (`ember merge`), the image
# one render of N spp makes, bit for bit.
#
#   scripts/farm/slurm-render.sh SCENE --spp N --tasks K --dir DIR [--out NAME.exr]
#       [--ember PATH] [-- SBATCH_OPTION...]
#
# DIR must be on a filesystem every node sees. A task the scheduler stops
# (preemption, scancel --signal=TERM, the time limit with --signal=TERM@60)
# gets SIGTERM: ember writes what it has (its shard is whole: writes are atomic)
# and the task requeues itself; the requeued task resumes the shard
# (`--resume`) instead of starting over. Progress: scripts/farm/progress.sh DIR.
set -euo pipefail
usage() { sed -n '2,16p' "$0" >&2; exit 2; }
scene="" spp="" tasks="" dir="" out="render.exr"
ember=$(cd "$(dirname "$0")/../.." && pwd)/build/ember
sbatch_opts=()
[ $# -ge 1 ] || usage
scene=$1; shift
while [ $# -gt 0 ]; do
  case $1 in
    --spp) spp=$2; shift 2 ;;
    --tasks) tasks=$2; shift 2 ;;
    --dir) dir=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --ember) ember=$2; shift 2 ;;
    --) shift; sbatch_opts=("$@"); break ;;
    *) echo "slurm-render.sh: unknown option $1" >&2; usage ;;
  esac
done
[ -n "$spp" ] && [ -n "$tasks" ] && [ -n "$dir" ] || usage
[[ $spp =~ ^[1-9][0-9]*$ && $tasks =~ ^[1-9][0-9]*$ ]] || { echo "slurm-render.sh: --spp and --tasks must be positive integers" >&2; exit 2; }
[ "$tasks" -le "$spp" ] || { echo "slurm-render.sh: --tasks $tasks is more than --spp $spp" >&2; exit 2; }
[ -f "$scene" ] || { echo "slurm-render.sh: $scene: scene file not found" >&2; exit 2; }
[ -x "$ember" ] || { echo "slurm-render.sh: $ember: no ember binary (build it, or give --ember)" >&2; exit 2; }
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
scene=$(cd "$(dirname "$scene")" && pwd)/$(basename "$scene")
echo "$spp $tasks" >"$dir/farm.txt"  # spp and tasks, for progress.sh

# Task i of the array: its range, rendered or resumed; on SIGTERM, requeued.
cat >"$dir/task.sh" <<TASK
#!/usr/bin/env bash
set -uo pipefail
i=\$SLURM_ARRAY_TASK_ID
a=\$(( i * $spp / $tasks )); b=\$(( (i + 1) * $spp / $tasks ))
shard="$dir/shard-\$i.exr"
resume=()
[ -f "\$shard.film" ] && resume=(--resume "\$shard")
# ember is the task's child: the scheduler's SIGTERM reaches it through the trap.
"$ember" render "$scene" --samples "\$a:\$b" -o "\$shard" --quiet --no-preview "\${resume[@]}" &
pid=\$!
trap 'kill -TERM \$pid 2>/dev/null' TERM
wait \$pid; rc=\$?
# A signal ends the first wait early: wait again for ember to finish writing.
if [ \$rc -gt 128 ] && kill -0 \$pid 2>/dev/null; then wait \$pid; rc=\$?; fi
if [ \$rc -eq 130 ]; then
  echo "ember task \$i: stopped with its shard written; requeued to resume it" >&2
  scontrol requeue "\${SLURM_ARRAY_JOB_ID}_\${i}" || true
  exit 0
fi
exit \$rc
TASK
chmod +x "$dir/task.sh"

array=$(sbatch --parsable --array="0-$((tasks - 1))" --requeue --job-name=ember-render --output="$dir/task-%a.log" --open-mode=append \
        "${sbatch_opts[@]}" "$dir/task.sh")
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" --job-name=ember-merge --output="$dir/merge.log" \
        "${sbatch_opts[@]}" --wrap="'$ember' merge $(for i in $(seq 0 $((tasks - 1))); do printf "'%s' " "$dir/shard-$i.exr"; done) -o '$dir/$out' --spp $spp --no-preview")
merge=${merge%%;*}
echo "ember: submitted render array $array ($tasks tasks, $spp spp) and merge $merge -> $dir/$out"
