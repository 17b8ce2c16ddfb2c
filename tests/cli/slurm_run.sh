#!/usr/bin/env bash
# A real Slurm run (issue #15): a single-node cluster on this machine (munged, slurmctld, slurmd from Debian's munge
# and slurm-wlm, started and stopped here, in a temporary folder, on ports of their own), `reproduce --budget smoke
# --emit-slurm` submitted through its submit.sh, the stage arrays and the report job waited for; the report must
# equal the local `reproduce --budget smoke` of the same seeds in REFERENCE.
# Usage: slurm_run.sh SRATRL REFERENCE_DIR [TIMEOUT_S]
set -u
cli=$1
reference=$2
timeout=${3:-900}
for tool in munged mungekey slurmctld slurmd sbatch squeue; do
  command -v "$tool" > /dev/null || PATH=$PATH:/usr/sbin
  command -v "$tool" > /dev/null || { echo "missing $tool: apt-get install slurm-wlm munge (scripts/install-deps.sh)"; exit 1; }
done
dir=$(mktemp -d)
export SLURM_CONF=$dir/slurm.conf
stop() {  # the daemons, then the folder
  local pids=""
  for f in slurmd slurmctld munged; do
    [[ -f $dir/$f.pid ]] && pids+=" $(cat "$dir/$f.pid")"
  done
  for p in $pids; do kill "$p" 2>/dev/null; done
  for _ in $(seq 50); do
    alive=0
    for p in $pids; do kill -0 "$p" 2>/dev/null && alive=1; done
    (( alive )) || break
    sleep 0.2
  done
  for p in $pids; do kill -9 "$p" 2>/dev/null; done
  rm -rf "$dir"
}
trap stop EXIT
mkdir -p "$dir/state" "$dir/spool" "$dir/log"
mungekey --create --keyfile="$dir/munge.key" || exit 1
chmod 600 "$dir/munge.key"
munged --force --socket="$dir/munge.sock" --key-file="$dir/munge.key" --log-file="$dir/log/munged.log" \
  --pid-file="$dir/munged.pid" --seed-file="$dir/munged.seed" || { cat "$dir/log/munged.log"; exit 1; }
port=$((20000 + $$ % 20000))  # two daemons' ports, away from a real cluster's 6817/6818
host=$(hostname -s)
cat > "$SLURM_CONF" <<CONF
ClusterName=sratrltest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=$(id -un)
SlurmdUser=$(id -un)
AuthType=auth/munge
AuthInfo=socket=$dir/munge.sock
CredType=cred/munge
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=$(( $(free -m | awk '/Mem:/{print $2}') * 9 / 10 )) State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
# slurmd 22.05 starts a cgroup plugin even when nothing uses it, and its autodetection fails where /sys/fs/cgroup is
# not mounted (a chroot, some containers); the v1 plugin only loads.
echo "CgroupPlugin=cgroup/v1" > "$dir/cgroup.conf"
slurmctld -f "$SLURM_CONF" || { cat "$dir/log/slurmctld.log"; exit 1; }
slurmd -f "$SLURM_CONF" || { cat "$dir/log/slurmd.log"; exit 1; }
for _ in $(seq 60); do
  sinfo -h -o %t 2>/dev/null | grep -q idle && break
  sleep 1
done
sinfo -h -o %t | grep -q idle || { echo "the node did not come up"; tail -20 "$dir"/log/slurm*.log; exit 1; }
start=$(date +%s)
"$cli" reproduce --budget smoke --out "$dir/r" --emit-slurm "$dir/slurm" > "$dir/emit.log" 2>&1 || { cat "$dir/emit.log"; exit 1; }
bash "$dir/slurm/submit.sh" > "$dir/submit.log" 2>&1 || { cat "$dir/submit.log"; exit 1; }
jobs=$(grep -c . "$dir/submit.log")
while [[ -n $(squeue -h 2>/dev/null) ]]; do
  if (( $(date +%s) - start > timeout )); then
    echo "the Slurm chain did not finish in ${timeout} s"; squeue; tail -20 "$dir"/r/slurm/*.log; exit 1
  fi
  sleep 2
done
wall=$(( $(date +%s) - start ))
[[ -f $dir/r/report.md ]] || { echo "no report after the chain"; tail -20 "$dir"/log/slurmctld.log "$dir"/r/slurm/*.log; exit 1; }
"$(dirname "$0")/same_report.sh" "$reference" "$dir/r" || exit 1
echo "Slurm chain of ${jobs} submissions ran in ${wall} s: tables, curves and report equal the local run's"
