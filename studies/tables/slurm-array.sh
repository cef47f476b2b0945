#!/usr/bin/env bash
# A study as a SLURM job array: every array task runs one shard (its share of the work units,
# a whole packing's points together) into its own study folder, and a dependent job merges them.
#
# Run:   STUDY=studies/tables/phi-ddem.json OUT=phi-ddem sbatch --array=0-15 studies/tables/slurm-array.sh
#        then, when every task has finished:
#        ddem study merge phi-ddem.shard-* -o phi-ddem
#        (or submit the merge as  sbatch --dependency=afterok:<array job id> --wrap "ddem study merge ...")
# A killed or timed-out task resumes from its journal when resubmitted with the same index.
# With an MPI build (cmake -DDDEM_WITH_MPI=ON) one allocation can run the whole study instead:
#        srun -n 64 ddem study "$STUDY" -o "$OUT"
#SBATCH --job-name=ddem-study
#SBATCH --cpus-per-task=8
#SBATCH --time=02:00:00
set -euo pipefail
: "${STUDY:?set STUDY to the study file}" "${OUT:?set OUT to the output folder prefix}"
k=${SLURM_ARRAY_TASK_ID:?run this as an array job}
n=${SLURM_ARRAY_TASK_COUNT:?run this as an array job}
ddem study --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "$k/$n" "$STUDY" -o "$OUT.shard-$k"
