#!/bin/sh
# A single-node Slurm on this machine for the tests (needs root and the Debian packages
# slurm-wlm and munge, which `make test` installs through .ci/deps.sh).
#
#   tests/slurm-cluster.sh start DIR   munged, slurmctld and `slurmd -N localhost` with a
#                                      generated slurm.conf in DIR (high ports, no cgroup
#                                      plugin: proctrack/linuxproc, task/none, so that it
#                                      runs in a container or chroot); prints the line
#                                      SLURM_CONF=DIR/slurm.conf once the node is idle
#                                      (at once if DIR's cluster already runs)
# `make slurm-local` starts one in SLURM_DIR (default /tmp/lcebeam-slurm) for trying it.
#
# Why not cgroups: proctrack/cgroup and task/cgroup need a cgroup hierarchy slurmd may
# write, with the controllers delegated to it; a VM or container without systemd's
# delegation has none, the plugin's init() fails ("proctrack/cgroup: Plugin init()
# callback failed") and the node is drained.  proctrack/linuxproc follows a job's
# processes by their parent pids (a process that daemonizes would escape it: lcebeam's
# do not), task/none binds no CPUs; ReturnToService=2 lets the node come back by itself.
#   tests/slurm-cluster.sh stop DIR    stops the three daemons by their pid files
#
# Everything (key, socket, state, spool, logs, pids) lives in DIR; nothing in /etc or /var.
set -u
cmd=${1:-}; d=${2:-}
[ -n "$cmd" ] && [ -n "$d" ] || { echo "usage: $0 start|stop DIR" >&2; exit 2; }

stop() {
  # the jobs first: a batch step (slurmstepd) outlives a stopped slurmd
  if [ -s "$d/slurmctld.pid" ] && kill -0 "$(cat "$d/slurmctld.pid")" 2>/dev/null; then
    SLURM_CONF="$d/slurm.conf" scancel --full --partition=test 2>/dev/null
    i=0; while [ -n "$(SLURM_CONF="$d/slurm.conf" squeue -h 2>/dev/null)" ] && [ $i -lt 100 ]; do
      sleep 0.1; i=$((i + 1)); done
  fi
  for p in slurmd slurmctld munged; do
    [ -s "$d/$p.pid" ] || continue
    pid=$(cat "$d/$p.pid")
    kill "$pid" 2>/dev/null
    i=0; while kill -0 "$pid" 2>/dev/null && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
    kill -9 "$pid" 2>/dev/null
    rm -f "$d/$p.pid"
  done
}

if [ "$cmd" = stop ]; then stop; exit 0; fi
[ "$cmd" = start ] || { echo "usage: $0 start|stop DIR" >&2; exit 2; }
if [ -s "$d/slurmctld.pid" ] && kill -0 "$(cat "$d/slurmctld.pid")" 2>/dev/null; then
  echo "slurm-cluster: already running in $d" >&2; echo "SLURM_CONF=$d/slurm.conf"; exit 0
fi
[ "$(id -u)" = 0 ] || { echo "slurm-cluster: needs root (slurmd runs jobs as their user)" >&2; exit 3; }
for p in munged mungekey slurmctld slurmd sbatch sinfo; do
  command -v $p >/dev/null 2>&1 || [ -x /usr/sbin/$p ] || { echo "slurm-cluster: $p missing (Debian packages slurm-wlm munge)" >&2; exit 3; }
done
PATH=$PATH:/usr/sbin
mkdir -p "$d/sock" "$d/state" "$d/spool" || exit 1
chmod 711 "$d"; chmod 755 "$d/sock"   # munged: the socket's folders must be searchable
mungekey --create --keyfile="$d/munge.key" 2>/dev/null || { echo "slurm-cluster: mungekey failed" >&2; exit 1; }
munged --key-file="$d/munge.key" --socket="$d/sock/munge.sock" --pid-file="$d/munged.pid" \
  --log-file="$d/munged.log" --seed-file="$d/munged.seed" || { cat "$d/munged.log" >&2; exit 1; }

# two free-looking high ports (a clash only fails this test run)
base=$(( 40000 + ($$ * 7) % 20000 ))
cat > "$d/slurm.conf" <<EOF
ClusterName=lcetest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$base
SlurmdPort=$((base + 1))
AuthType=auth/munge
AuthInfo=socket=$d/sock/munge.sock
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/slurmctld.log
SlurmdLogFile=$d/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc 2>/dev/null || echo 1) State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$d/slurm.conf"
slurmctld -f "$SLURM_CONF" || { tail -5 "$d/slurmctld.log" >&2; stop; exit 1; }
slurmd -f "$SLURM_CONF" -N localhost || { tail -5 "$d/slurmd.log" >&2; stop; exit 1; }
i=0
until sinfo -h -o %t 2>/dev/null | grep -q idle; do
  i=$((i + 1))
  if [ $i -gt 150 ]; then
    echo "slurm-cluster: the node did not come up in 30 s" >&2
    tail -5 "$d/slurmctld.log" "$d/slurmd.log" >&2; stop; exit 1
  fi
  sleep 0.2
done
echo "SLURM_CONF=$SLURM_CONF"
