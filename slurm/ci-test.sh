#!/usr/bin/env bash
# Runs a sharded smoke campaign on a real one-node Slurm cluster and checks that the merged
# result equals the single-process campaign; then a subset simulation sharded level by level
# (`canopy slurm --method subset`: each level's array, then its barrier job, which submits the
# next level's), whose estimate and part files must equal the single process's bit for bit.
# Usage: slurm/ci-test.sh CANOPY_BINARY
# Installs nothing itself (.ci/run installs slurmctld, slurmd, slurm-client, munge); starts
# munged, slurmctld and slurmd by hand and stops them on exit.
set -euo pipefail
canopy=$(realpath "$1")
cd "$(dirname "$0")/.."
host=$(hostname -s)
cpus=$(nproc)
state=$(mktemp -d /tmp/canopy-slurm.XXXXXX)
mkdir -p "$state/slurmctld" "$state/slurmd" /etc/slurm
sed -e "s/@HOST@/$host/g" -e "s/@CPUS@/$cpus/g" -e "s#@STATE@#$state#g" slurm/slurm.conf.in > /etc/slurm/slurm.conf

pids=()
cleanup() {
  status=$?
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  # munged runs under su as the munge user: stop the daemon itself, then its su parent
  pkill -u munge -x munged 2>/dev/null || true
  if [ -n "${munge_pid:-}" ]; then kill "$munge_pid" 2>/dev/null || true; wait "$munge_pid" 2>/dev/null || true; fi
  if [ "$status" -ne 0 ]; then
    echo "slurm test failed; daemon logs:" >&2
    tail -n 40 "$state"/*.log "$state"/*.stderr >&2 2>/dev/null || true
  fi
  rm -rf "$state" "${work:-}"
}
trap cleanup EXIT

# munge: a key, its directories, and the daemon in the foreground-less mode
if [ ! -s /etc/munge/munge.key ]; then
  mkdir -p /etc/munge
  dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
mkdir -p /run/munge /var/lib/munge /var/log/munge
chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge
chmod 0700 /etc/munge /var/lib/munge /var/log/munge
chmod 0400 /etc/munge/munge.key
chmod 0755 /run/munge
su -s /bin/sh munge -c '/usr/sbin/munged --foreground' 2> "$state/munged.stderr" &
munge_pid=$!
for _ in $(seq 50); do [ -S /run/munge/munge.socket.2 ] && break; sleep 0.1; done
munge -n | unmunge > /dev/null

slurmctld -D -f /etc/slurm/slurm.conf 2> "$state/slurmctld.stderr" &
pids+=($!)
slurmd -D -f /etc/slurm/slurm.conf 2> "$state/slurmd.stderr" &
pids+=($!)
for _ in $(seq 100); do
  if sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then break; fi
  sleep 0.2
done
sinfo

work=$(mktemp -d /tmp/canopy-slurm-work.XXXXXX)
# absolute paths: the provenance in each part file names the inputs, and the array tasks run the
# same command line from the job's directory
args=(--dispersions "$PWD/dispersions/smoke.yaml" -n 24 --seed 77 --batch-size 3)
# a campaign directory with a space and a `$(...)` in its name: every script quotes it
sharded="$work/sharded \$(touch PWNED)"
"$canopy" slurm "${args[@]}" --shards 4 --out "$sharded"
# the array, waited for; then the merge and check job, as submit.sh would chain them, from the
# campaign directory as submit.sh does (the jobs' logs go to their working directory)
(cd "$sharded" && sbatch --wait shards.sbatch && sbatch --wait merge.sbatch)
cat "$sharded"/slurm-merge-*.out
if find "$work" -name PWNED | grep -q .; then
  echo "slurm: a command in the campaign directory's name was run" >&2
  exit 1
fi
"$canopy" run "${args[@]}" --threads 2 --quiet --out "$work/single"
for f in "$work"/single/summary/part-*.parquet; do
  cmp "$f" "$sharded/summary/$(basename "$f")"
done
n_sharded=$(ls "$sharded"/summary/part-*.parquet | wc -l)
n_single=$(ls "$work"/single/summary/part-*.parquet | wc -l)
[ "$n_sharded" -eq "$n_single" ]
echo "slurm: 4-task array merged equals the single-process campaign ($n_single part files)"

# subset simulation: the first level's array and barrier from submit.sh; each barrier submits
# the next level's array and barrier, until the estimate is done and the queue is empty
scenario="$PWD/scenarios/single-chute-descent.yaml"
subset=(--method subset --failure 'line.riser.peak_n > 90000' --samples-per-level 40 --seed 3)
ssharded="$work/subset \$(touch PWNED)"
"$canopy" slurm "$scenario" "${subset[@]}" --shards 3 --out "$ssharded"
"$ssharded/submit.sh"
for _ in $(seq 1200); do
  if [ -z "$(squeue -h -o %i 2>/dev/null)" ]; then break; fi
  sleep 0.25
done
cat "$ssharded"/slurm-barrier-*.out
if find "$work" -name PWNED | grep -q .; then
  echo "slurm: a command in the subset campaign directory's name was run" >&2
  exit 1
fi
"$canopy" run "$scenario" "${subset[@]}" --threads 2 --quiet --out "$work/subset-single"
python3 - "$work/subset-single" "$ssharded" <<'PY'
import json, sys
a, b = (json.load(open(f"{d}/manifest.json")) for d in sys.argv[1:])
assert b["complete"], "the sharded subset campaign did not finish"
ea, eb = a["subset"]["estimate"], b["subset"]["estimate"]
assert ea == eb, f"estimates differ:\n{ea}\n{eb}"
print(f"slurm: sharded subset simulation, {len(eb['levels'])} levels in 3-task arrays: P = {eb['probability']!r}, the single-process estimate exactly")
PY
for f in "$work"/subset-single/summary/part-*.parquet; do
  cmp "$f" "$ssharded/summary/$(basename "$f")"
done
[ "$(ls "$ssharded"/summary/part-*.parquet | wc -l)" -eq "$(ls "$work"/subset-single/summary/part-*.parquet | wc -l)" ]
