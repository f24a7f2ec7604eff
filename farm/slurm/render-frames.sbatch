#!/bin/bash
# render-frames.sbatch - render an animation's frames, one contiguous chunk per array task.
#
# Submit from the project folder (paths are relative to where you submit):
#   sbatch --array=0-7 farm/slurm/render-frames.sbatch scenes/blockmovie.toml 0-7 8 frames/
# Task K renders the K-th of N chunks of the range into OUT/frame####.png (#### = frame).
# One frame per task: as many chunks as frames (0-899 900 with --array=0-899%50, say).
#
# Arguments (or the environment variable beside each, when the argument is left out):
#   1  SCENE   scene file                          RT_SCENE
#   2  RANGE   frames A-B (or A-B:STEP, or N)      RT_FRAMES
#   3  N       number of chunks = array size       RT_CHUNKS
#   4  OUT     output folder (created if missing)  RT_OUT     (default: frames)
#   5… FLAGS   extra rt flags, e.g. --width 640 --height 360
#                                                  RT_FLAGS   (split on spaces)
# RT is the rt binary to run (default: rt from PATH).
# Each task uses --cpus-per-task threads (unless FLAGS give --threads).
#
#SBATCH --job-name=rt-frames
#SBATCH --ntasks=1
# Threads per task: raise this to give each task more cores.
#SBATCH --cpus-per-task=1
#SBATCH --output=rt-frames-%A_%a.log
set -euo pipefail

SCENE=${1:-${RT_SCENE:-}}
RANGE=${2:-${RT_FRAMES:-}}
N=${3:-${RT_CHUNKS:-}}
OUT=${4:-${RT_OUT:-frames}}
if [ $# -gt 4 ]; then FLAGS=("${@:5}"); else read -ra FLAGS <<<"${RT_FLAGS:-}"; fi

die() { echo "render-frames: $*" >&2; exit 2; }
[ -n "$SCENE" ] && [ -n "$RANGE" ] && [ -n "$N" ] ||
  die "usage: sbatch --array=0-7 render-frames.sbatch SCENE.toml 0-7 8 OUT/ [RT FLAGS...]"
[[ $N =~ ^[1-9][0-9]*$ ]] || die "chunk count must be a positive integer, got '$N'"
K=${RT_TASK_INDEX:-${SLURM_ARRAY_TASK_ID:-}}
[ -n "$K" ] || die "no task index: submit as an array (sbatch --array=0-$((N - 1)) ...)"
[ "$K" -lt "$N" ] || die "task index $K is outside 0-$((N - 1)): submit with --array=0-$((N - 1))"

THREADS=(--threads "${SLURM_CPUS_PER_TASK:-1}")
case " ${FLAGS[*]} " in *" --threads "*|*" --threads="*) THREADS=();; esac

mkdir -p "$OUT"
echo "render-frames: chunk $K of $N of frames $RANGE of $SCENE on $(hostname -s), job ${SLURM_JOB_ID:-?}"
exec "${RT:-rt}" render "$SCENE" --frames "$RANGE" --chunk "auto/$N" -o "$OUT/frame####.png" "${THREADS[@]}" "${FLAGS[@]}"
