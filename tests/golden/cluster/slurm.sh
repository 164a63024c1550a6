#!/usr/bin/env bash

#SBATCH -J dask-worker
#SBATCH -p normal
#SBATCH -A rl-project
#SBATCH -n 1
#SBATCH --cpus-per-task=4
#SBATCH --mem=8G
#SBATCH -t 01:00:00
#SBATCH --qos=short
export DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False
export NUMBA_CACHE_DIR=$HOME/.cache/sadsl-numba
python3 -m distributed.cli.dask_worker tcp://SCHEDULER:8786 --name sadsl-worker --nthreads 1 --memory-limit 1.86GiB --nworkers 4 --nanny --death-timeout 60
