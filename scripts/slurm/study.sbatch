#!/bin/bash
# A perigrain study on a Slurm cluster: a job array with one shard of the study per array task.
#
#   sbatch --array=1-8 scripts/slurm/study.sbatch scenes/paper_study.ron /scratch/paper_study
#
# Task K of an N-task array runs `perigrain study STUDY --shard K/N` into OUT/shard-K-of-N (K
# counts from 1 whatever the array's first index, so --array=0-7 works too). Every shard folder
# is resumable: resubmitting the same array after a timeout or a node failure runs only the tests
# that have no row yet. Once every task has ended, merge the shards and make the report:
#
#   perigrain report /scratch/paper_study/shard-*-of-8 --out /scratch/paper_study/merged
#
# or let Slurm do it: sbatch --dependency=afterok:<array job id> --wrap \
#   "perigrain report /scratch/paper_study/shard-*-of-8 --out /scratch/paper_study/merged"
#
# Arguments: STUDY (a study file), OUT (a folder on a file system every node sees), and optionally
# the perigrain binary (default: $PERIGRAIN, else `perigrain` on the PATH). A test is
# single-threaded by default and a task runs --cpus-per-task tests at once.
#SBATCH --job-name=perigrain-study
#SBATCH --cpus-per-task=2
#SBATCH --time=24:00:00
#SBATCH --output=perigrain-study-%A_%a.out
set -euo pipefail

study=${1:?usage: sbatch --array=1-N study.sbatch STUDY OUT [PERIGRAIN]}
out=${2:?usage: sbatch --array=1-N study.sbatch STUDY OUT [PERIGRAIN]}
bin=${3:-${PERIGRAIN:-perigrain}}

n=${SLURM_ARRAY_TASK_COUNT:?not a job array: submit with sbatch --array=1-N}
k=$((SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1))
threads=${SLURM_CPUS_PER_TASK:-1}

echo "perigrain study ${study}: shard ${k}/${n} on $(hostname) with ${threads} thread(s)"
exec "${bin}" study "${study}" --out "${out}/shard-${k}-of-${n}" --shard "${k}/${n}" \
    --threads "${threads}"
