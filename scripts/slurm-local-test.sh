#!/bin/sh
# Runs relief batch as a Slurm array job on a one-node Slurm cluster started here on
# localhost (Debian 12's slurm-wlm and munge; no systemd, no cgroups), and checks that the
# array's outputs equal one unsharded run's, byte for byte. Prints timings.
#
#   scripts/slurm-local-test.sh RELIEF_BINARY [TASKS]     (as root; --install first installs
#                                                          slurm-wlm and munge)
# Everything lives in one scratch folder that is removed at the end, daemons included.
set -eu
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "slurm-local-test.sh: needs root (munge and slurmd run as root here)"; exit 1; }
  exec sudo -E sh "$0" "$@"
fi
if [ "${1:-}" = "--install" ]; then
  shift
  if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get -o DPkg::Lock::Timeout=600 install -y -q --no-install-recommends slurm-wlm munge
  fi
fi
relief=$(readlink -f "${1:?usage: scripts/slurm-local-test.sh [--install] RELIEF_BINARY [TASKS]}")
tasks=${2:-4}
here=$(cd "$(dirname "$0")" && pwd)
t_start=$(date +%s.%N)
D=$(mktemp -d /tmp/relief-slurm-XXXXXX)
H=$(hostname -s)
conf="$D/slurm.conf"

stop_daemons() {
  for f in "$D/slurmd.pid" "$D/slurmctld.pid"; do
    [ -f "$f" ] && kill "$(cat "$f")" 2>/dev/null || true
  done
  [ -n "${munged_pid:-}" ] && kill "$munged_pid" 2>/dev/null || true
  sleep 1
  rm -rf "$D"
}
trap stop_daemons EXIT INT TERM

# ---- munge ----------------------------------------------------------------------------------
mkdir -p /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge 2>/dev/null || true
[ -f /etc/munge/munge.key ] || { dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2>/dev/null; chown munge:munge /etc/munge/munge.key; chmod 400 /etc/munge/munge.key; }
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  su -s /bin/sh munge -c "/usr/sbin/munged --pid-file=$D/munged.pid" 2>/dev/null ||
    su -s /bin/sh munge -c /usr/sbin/munged
  sleep 1
  munged_pid=$(cat "$D/munged.pid" 2>/dev/null || true)
fi
munge -n | unmunge >/dev/null || { echo "munge does not work"; exit 1; }

# ---- slurmctld + slurmd -----------------------------------------------------------------------
mkdir -p "$D/state" "$D/spool"
cat > "$conf" <<EOF
ClusterName=local
SlurmctldHost=$H
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
SlurmctldLogFile=$D/slurmctld.log
SlurmdLogFile=$D/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
NodeName=$H CPUs=$(nproc) State=UNKNOWN
PartitionName=main Nodes=$H Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$conf"
slurmctld -f "$conf"
slurmd -f "$conf"
i=0
until sinfo -h -o %t 2>/dev/null | grep -q idle; do
  i=$((i + 1)); [ $i -gt 60 ] && { echo "slurm node never became idle"; cat "$D/slurmctld.log" "$D/slurmd.log"; exit 1; }
  sleep 0.5
done
t_cluster=$(date +%s.%N)

# ---- a batch: the demo assets and the example manifest, with its height maps twice -----------
mkdir -p "$D/a"
(cd "$D/a" && "$relief" -q demo -o relief-demo > /dev/null && "$relief" batch --example > m.json)
cp -r "$D/a" "$D/b"
(cd "$D/a" && "$relief" -q batch m.json --report full.json)
t_ref=$(date +%s.%N)

cd "$D/b"
RELIEF="$relief" sbatch --wait --array=0-$((tasks - 1)) --chdir="$D/b" --output="$D/b/slurm-%A_%a.log" \
  "$here/slurm-batch.sbatch" m.json reports
t_array=$(date +%s.%N)
"$relief" -q batch --merge-reports reports/shard-*.json --report merged.json
cd - > /dev/null

(cd "$D/a/batch-out" && find . -type f | sort) > "$D/a.list"
(cd "$D/b/batch-out" && find . -type f | sort) > "$D/b.list"
cmp -s "$D/a.list" "$D/b.list" || { echo "the array wrote other files:"; diff "$D/a.list" "$D/b.list"; exit 1; }
while read -r f; do cmp "$D/a/batch-out/$f" "$D/b/batch-out/$f" || { echo "differs: $f"; exit 1; }; done < "$D/a.list"
done_jobs=$(grep -o '"done": [0-9]*' "$D/b/merged.json" | head -1)
echo "slurm array of $tasks tasks: $(wc -l < "$D/a.list") files identical to the unsharded run; merged report $done_jobs"
for f in "$D"/b/slurm-*.log; do echo "--- $(basename "$f")"; cat "$f"; done
awk -v s="$t_start" -v c="$t_cluster" -v r="$t_ref" -v a="$t_array" -v e="$(date +%s.%N)" 'BEGIN {
  printf "times: cluster up %.1f s, demo + unsharded batch %.1f s, sbatch --wait of the array %.1f s, whole script %.1f s\n",
         c - s, r - c, a - r, e - s }'
