#!/usr/bin/env bash
# Install what the real-SLURM test (tests/slurm_cluster.rs) needs on Debian 12, idempotently:
#   slurm-wlm (slurmctld, slurmd, sbatch, srun, sacct, squeue: 22.05), munge (the
#   authentication daemon SLURM needs), libpmix-dev (the unversioned libpmix.so that
#   SLURM's mpi/pmix plugin loads: without it `srun --mpi=pmix` is not offered, and
#   Debian's OpenMPI, built against PMIx, cannot be launched by srun).
# apt-get runs only when something is missing. Nothing is started or configured here:
# the test writes its own slurm.conf in a temporary directory and starts the daemons.
set -euo pipefail

missing=()
command -v slurmctld >/dev/null 2>&1 || missing+=(slurmctld)
command -v slurmd >/dev/null 2>&1 || missing+=(slurmd)
command -v sbatch >/dev/null 2>&1 || missing+=(slurm-client)
command -v munged >/dev/null 2>&1 || missing+=(munge)
dpkg -s libpmix-dev >/dev/null 2>&1 || missing+=(libpmix-dev)
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup-slurm: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  # no service starts inside the package scripts (policy-rc.d exit 101): the test
  # starts its own daemons with its own configuration
  policy=/usr/sbin/policy-rc.d
  created_policy=0
  if [ ! -e "$policy" ]; then
    printf '#!/bin/sh\nexit 101\n' | $sudo tee "$policy" >/dev/null
    $sudo chmod 755 "$policy"
    created_policy=1
  fi
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
    slurmctld slurmd slurm-client munge libpmix-dev
  [ "$created_policy" = 1 ] && $sudo rm -f "$policy"
else
  echo "setup-slurm: slurmctld, slurmd, slurm-client, munge, libpmix-dev already present"
fi
echo "setup-slurm: $(slurmctld -V) ($(command -v slurmctld)), munge $(munged -V 2>&1 | head -1)"
