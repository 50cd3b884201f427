#!/bin/bash
# Proves scripts/slurm/study.sbatch on a real Slurm: starts a one-node cluster on this machine
# (Debian's slurm-wlm + munge: munged as the munge user, slurmctld and slurmd as root, with a
# config in a temporary folder naming this host), submits the tiny study as a 2-task job array,
# waits, merges the shards with `perigrain report`, runs the same study unsharded, and compares.
# Stops every daemon it started (by pid) on exit. Needs root.
#
#   cargo build --release && sudo scripts/slurm/local_test.sh [STUDY]
#
# Exit status 0 when the merged result equals the unsharded one.
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
study=${1:-${root}/tests/scenes/ok/study_tiny.ron}
bin=${PERIGRAIN:-${root}/target/release/perigrain}
[[ -x ${bin} ]] || { echo "no ${bin}: run cargo build --release first" >&2; exit 1; }
[[ $(id -u) == 0 ]] || { echo "needs root (slurmctld, slurmd and munged are started here)" >&2; exit 1; }
if ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
    apt-get install -y slurm-wlm munge
fi

tmp=$(mktemp -d /tmp/perigrain-slurm.XXXXXX)
chmod 755 "${tmp}"
host=$(hostname -s)
cleanup() {
    for pidfile in "${tmp}/slurmd.pid" "${tmp}/slurmctld.pid" "${tmp}/munge-run/munged.pid"; do
        if [[ -s ${pidfile} ]]; then kill "$(cat "${pidfile}")" 2> /dev/null || true; fi
    done
}
trap cleanup EXIT

# munge: a key, its folders, and munged running as the munge user on a private socket.
install -d -o munge -g munge -m 0700 "${tmp}/munge"
install -d -o munge -g munge -m 0755 "${tmp}/munge-run"
if [[ ! -s /etc/munge/munge.key ]]; then
    install -d -o munge -g munge -m 0700 /etc/munge
    dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
    chown munge:munge /etc/munge/munge.key
    chmod 0400 /etc/munge/munge.key
fi
socket=${tmp}/munge-run/munge.socket
runuser -u munge -- /usr/sbin/munged --socket="${socket}" --pid-file="${tmp}/munge-run/munged.pid" \
    --log-file="${tmp}/munge/munged.log" --seed-file="${tmp}/munge/munged.seed"

cat > "${tmp}/slurm.conf" << CONF
ClusterName=perigrain
SlurmctldHost=${host}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=${socket}
CredType=cred/munge
StateSaveLocation=${tmp}/state
SlurmdSpoolDir=${tmp}/spool
SlurmctldPidFile=${tmp}/slurmctld.pid
SlurmdPidFile=${tmp}/slurmd.pid
SlurmctldLogFile=${tmp}/slurmctld.log
SlurmdLogFile=${tmp}/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
ReturnToService=2
NodeName=${host} CPUs=$(nproc) State=UNKNOWN
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
mkdir -p "${tmp}/state" "${tmp}/spool"
export SLURM_CONF=${tmp}/slurm.conf
/usr/sbin/slurmctld -f "${SLURM_CONF}"
/usr/sbin/slurmd -f "${SLURM_CONF}" -N "${host}"

echo "waiting for node ${host}"
for _ in $(seq 60); do
    state=$(sinfo -h -n "${host}" -o %t 2> /dev/null || true)
    [[ ${state} == idle* ]] && break
    sleep 1
done
sinfo

out=${tmp}/out
start=$(date +%s)
job=$(sbatch --parsable --wait --array=0-1 --cpus-per-task=1 \
    --output="${tmp}/study-%A_%a.out" "${root}/scripts/slurm/study.sbatch" "${study}" "${out}" "${bin}")
echo "job array ${job} done in $(($(date +%s) - start)) s"
sacct -j "${job}" 2> /dev/null || true
for f in "${tmp}"/study-*.out; do echo "--- ${f}"; cat "${f}"; done

"${bin}" report "${out}"/shard-1-of-2 "${out}"/shard-2-of-2 --out "${out}/merged"
"${bin}" study "${study}" --out "${tmp}/unsharded" --quiet

# Rows without the timing columns (wall_seconds, threads: the last two), sorted.
rows() { sed -E '1d; s/,[^,]*,[^,]*$//' "$1" | sort; }
status=0
for f in tests.csv references.csv; do
    if diff <(rows "${out}/merged/${f}") <(rows "${tmp}/unsharded/${f}") > /dev/null; then
        echo "${f}: merged shards equal the unsharded study ($(rows "${out}/merged/${f}" | wc -l) rows)"
    else
        echo "${f}: merged shards DIFFER from the unsharded study"; status=1
    fi
done
if cmp -s "${out}/merged/fits.json" "${tmp}/unsharded/fits.json"; then
    echo "fits.json: identical"
else
    echo "fits.json: DIFFERS"; status=1
fi
echo "files in ${tmp}"
exit ${status}
