#!/bin/bash
# An ensemble of rides as a Slurm job array (docs/ensembles.md): each array
# task rides one shard of the realisations; a dependent job merges them.
#
#   sbatch configs/slurm_ensemble.sh            # the shards, then the merge
#
# Settings (override with sbatch --export=ALL,REALISATIONS=200,…):
#   REALISATIONS  realisations of the whole ensemble (default 200)
#   SHARDS        array tasks (default 10; must match --array below)
#   OUT           folder for the shards and the merged result (default ensemble)
#   ARGS          further simulate flags, the same for every shard
#                 (default: --model all)
#
# The shards write $OUT/shard_I/ensemble_partial.json; the merge writes
# $OUT/merged/ensemble.json, byte for byte what one run of all the
# realisations writes. Any scheduler that sets an index works the same way:
# give the task index as I in --shard I/K.
#SBATCH --job-name=hysfit-ensemble
#SBATCH --array=1-10
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=hysfit-ensemble-%A_%a.log
set -euo pipefail
REALISATIONS=${REALISATIONS:-200}
SHARDS=${SHARDS:-10}
OUT=${OUT:-ensemble}
ARGS=${ARGS:---model all}
HYSFIT=${HYSFIT:-hysfit}

if [[ -n "${SLURM_ARRAY_TASK_ID:-}" ]]; then
    I=$SLURM_ARRAY_TASK_ID
    # shellcheck disable=SC2086
    "$HYSFIT" simulate $ARGS --realisations "$REALISATIONS" --shard "$I/$SHARDS" --out "$OUT/shard_$I"
    # the last task to finish would race the others; the merge is its own job
    if [[ "$I" == "1" ]]; then
        sbatch --dependency="afterok:${SLURM_ARRAY_JOB_ID}" --job-name=hysfit-merge \
            --wrap="$HYSFIT merge $OUT/shard_* --out $OUT/merged"
    fi
else
    echo "submit with: sbatch $0  (or run one shard by hand: SLURM_ARRAY_TASK_ID=1 bash $0)" >&2
    exit 2
fi
