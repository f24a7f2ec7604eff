#!/bin/bash
# render-tiles.sbatch - render one still as N tiles, one tile per Slurm array task.
#
# Submit from the project folder (paths are relative to where you submit):
#   sbatch --array=0-15 farm/slurm/render-tiles.sbatch scenes/chessboard.toml 16 tiles/
# and when every task has finished:
#   rt merge tiles/*.exr -o poster.png
#
# Arguments (or the environment variable beside each, when the argument is left out):
#   1  SCENE   scene file                          RT_SCENE
#   2  N       number of tiles = array size        RT_TILES
#   3  OUT     output folder (created if missing)  RT_OUT     (default: tiles)
#   4… FLAGS   extra rt flags, e.g. --width 1920 --height 1080 --aa 4
#                                                  RT_FLAGS   (split on spaces)
# RT is the rt binary to run (default: rt from PATH).
# Task K writes OUT/tile-KKK.exr: a linear EXR part that knows its place in the image.
# Each task uses --cpus-per-task threads (unless FLAGS give --threads).
#
#SBATCH --job-name=rt-tiles
#SBATCH --ntasks=1
# Threads per tile: raise this to give each task more cores.
#SBATCH --cpus-per-task=1
#SBATCH --output=rt-tiles-%A_%a.log
set -euo pipefail

SCENE=${1:-${RT_SCENE:-}}
N=${2:-${RT_TILES:-}}
OUT=${3:-${RT_OUT:-tiles}}
if [ $# -gt 3 ]; then FLAGS=("${@:4}"); else read -ra FLAGS <<<"${RT_FLAGS:-}"; fi

die() { echo "render-tiles: $*" >&2; exit 2; }
[ -n "$SCENE" ] && [ -n "$N" ] || die "usage: sbatch --array=0-15 render-tiles.sbatch SCENE.toml 16 OUT/ [RT FLAGS...]"
[[ $N =~ ^[1-9][0-9]*$ ]] || die "tile count must be a positive integer, got '$N'"
K=${RT_TASK_INDEX:-${SLURM_ARRAY_TASK_ID:-}}
[ -n "$K" ] || die "no task index: submit as an array (sbatch --array=0-$((N - 1)) ...)"
[ "$K" -lt "$N" ] || die "task index $K is outside 0-$((N - 1)): submit with --array=0-$((N - 1))"

# Zero-pad the tile number to at least 3 digits so that tiles/*.exr sorts in order.
PAD=${#N}; [ "$PAD" -ge 3 ] || PAD=3
HASHES=$(printf '%*s' "$PAD" '' | tr ' ' '#')
THREADS=(--threads "${SLURM_CPUS_PER_TASK:-1}")
case " ${FLAGS[*]} " in *" --threads "*|*" --threads="*) THREADS=();; esac

mkdir -p "$OUT"
echo "render-tiles: tile $K of $N of $SCENE on $(hostname -s), job ${SLURM_JOB_ID:-?}"
exec "${RT:-rt}" render "$SCENE" --tile "auto/$N" -o "$OUT/tile-$HASHES.exr" "${THREADS[@]}" "${FLAGS[@]}"
