#!/usr/bin/env bash
# A private single-node Slurm cluster for tests and for trying the job scripts
# of scripts/slurm/ on one machine (docs/cluster.md "A cluster on one machine").
#
#   local-cluster.sh run [--keep] -- COMMAND [ARG]...
#       Start a cluster in a fresh folder ${TMPDIR:-/tmp}/synthpipe-slurm.XXXXXX,
#       run COMMAND with SLURM_CONF (and SP_SLURM_DIR, the folder) set so that
#       sbatch, squeue, scontrol ... talk to it, then stop every daemon and
#       remove the folder, also when COMMAND or the start fails or the script
#       is interrupted.  Exits with COMMAND's status.  --keep leaves the folder
#       (configuration and logs) and prints its name.
#   local-cluster.sh start DIR
#       Start a cluster in the new or empty folder DIR and return once its node
#       is idle; prints the `export SLURM_CONF=...` line for the clients.
#   local-cluster.sh check
#       Exit 0 when a cluster can be started here, else 77 with the reason.
#   local-cluster.sh stop DIR
#       Cancel its jobs, stop its daemons (only the processes it started,
#       recognised by pid and command line) and leave DIR.
#
# The cluster: munged on a private socket and key (nothing system-wide is
# touched), slurmctld and slurmd of Debian's slurm-wlm on two free TCP ports,
# one node (this host at 127.0.0.1, all its CPUs) in one partition `main`,
# run as root without systemd or cgroups (proctrack/linuxproc, task/none).
# A `run` started after an earlier one was killed (kill -9, so it could not
# clean up) first stops that cluster's daemons and removes its folder.
#
# Exit status: that of COMMAND for `run`, 0 for start/stop/check; 77 when
# slurm-wlm or munge is not installed (the message says what to install) or
# when not run as root (ctest counts 77 as skipped); 1 when the cluster does not come up (the daemons' log tails
# are printed on stderr).
set -euo pipefail

prog=local-cluster.sh
die() { printf '%s: error: %s\n' "$prog" "$*" >&2; exit 1; }
note() { printf '%s: %s\n' "$prog" "$*" >&2; }

# Waiting limits, in seconds.
SP_SLURM_START_TIMEOUT=${SP_SLURM_START_TIMEOUT:-60}
SP_SLURM_STOP_TIMEOUT=${SP_SLURM_STOP_TIMEOUT:-30}

require_programs() {
    local missing=() p
    for p in munged munge slurmctld slurmd sbatch squeue scontrol sinfo scancel; do
        command -v "$p" >/dev/null 2>&1 || missing+=("$p")
    done
    if ((${#missing[@]} > 0)); then
        printf '%s: not installed: %s; install the Debian packages slurm-wlm and munge ' \
            "$prog" "${missing[*]}" >&2
        printf '(scripts/install-deps.sh as root)\n' >&2
        exit 77
    fi
    if ((EUID != 0)); then
        printf '%s: needs root: the daemons run the jobs as root (SlurmUser=root)\n' "$prog" >&2
        exit 77
    fi
}

# Two distinct TCP ports that are free now on every address.
free_ports() {
    python3 - <<'EOF'
import socket
socks = []
for _ in range(2):
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.bind(("", 0))
    socks.append(s)
print(" ".join(str(s.getsockname()[1]) for s in socks))
for s in socks:
    s.close()
EOF
}

# is_ours PID PATTERN: PID is alive and its command line contains PATTERN.
is_ours() {
    local pid=$1 pattern=$2 cmd
    [[ "$pid" =~ ^[0-9]+$ ]] || return 1
    cmd=$(tr '\0' ' ' 2>/dev/null <"/proc/$pid/cmdline") || return 1
    [[ "$cmd" == *"$pattern"* ]]
}

# stop_pid NAME PID PATTERN: SIGTERM, wait, SIGKILL if still alive.
stop_pid() {
    local name=$1 pid=$2 pattern=$3 i
    is_ours "$pid" "$pattern" || return 0
    kill -TERM "$pid" 2>/dev/null || return 0
    for ((i = 0; i < SP_SLURM_STOP_TIMEOUT * 10; i++)); do
        is_ours "$pid" "$pattern" || return 0
        sleep 0.1
    done
    note "$name (pid $pid) ignored SIGTERM for ${SP_SLURM_STOP_TIMEOUT} s; sending SIGKILL"
    kill -KILL "$pid" 2>/dev/null || true
    for ((i = 0; i < 50; i++)); do
        is_ours "$pid" "$pattern" || return 0
        sleep 0.1
    done
    note "$name (pid $pid) is still running after SIGKILL"
    return 1
}

# The slurmstepd processes of the cluster whose configuration is $1: slurmd is
# started with SLURM_CONF in its environment, which its step daemons inherit.
stepd_pids() {
    local conf=$1 p
    for p in /proc/[0-9]*; do
        [[ "$(cat "$p/comm" 2>/dev/null)" == slurmstepd ]] || continue
        if tr '\0' '\n' 2>/dev/null <"$p/environ" | grep -qxF "SLURM_CONF=$conf"; then
            printf '%s\n' "${p#/proc/}"
        fi
    done
}

# pid_of DIR NAME: the pid recorded for daemon NAME, or nothing.
pid_of() {
    if [[ -f "$1/pids/$2" ]]; then
        cat "$1/pids/$2"
    fi
}

tail_logs() {
    local dir=$1 f
    for f in "$dir"/log/*; do
        [[ -s "$f" ]] || continue
        printf '%s: --- last lines of %s ---\n' "$prog" "$f" >&2
        tail -n 20 "$f" >&2
    done
}

write_conf() {
    local dir=$1 ctld_port=$2 slurmd_port=$3 host cpus mem_mib
    host=$(hostname -s)
    cpus=$(nproc --all)
    # 80 % of the physical memory, in MiB: slurmd refuses to register a node
    # that claims more than it has.
    mem_mib=$(awk '/^MemTotal:/ { printf "%d", $2 * 0.8 / 1024 }' /proc/meminfo)
    cat >"$dir/slurm.conf" <<EOF
# Written by scripts/slurm/local-cluster.sh; removed with the cluster.
ClusterName=synthpipe
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
# A merge job whose shards failed (afterok never satisfied) is cancelled
# instead of pending for ever.
SchedulerParameters=kill_invalid_depend
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=600
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mib State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

# launch DIR NAME COMMAND...: start a daemon in the foreground as a background
# job of this script, its output in DIR/log/NAME.out, its pid in DIR/pids/NAME.
launch() {
    local dir=$1 name=$2
    shift 2
    SLURM_CONF="$dir/slurm.conf" "$@" </dev/null >>"$dir/log/$name.out" 2>&1 &
    printf '%s\n' "$!" >"$dir/pids/$name"
}

# wait_for DIR SECONDS WHAT COMMAND...: poll COMMAND every 0.2 s.
wait_for() {
    local dir=$1 seconds=$2 what=$3 i
    shift 3
    for ((i = 0; i < seconds * 5; i++)); do
        if "$@" >/dev/null 2>&1; then
            return 0
        fi
        sleep 0.2
    done
    note "timed out after $seconds s waiting for $what"
    tail_logs "$dir"
    return 1
}

munge_ok() {
    munge -S "$1/munge/munge.socket" -n | unmunge -S "$1/munge/munge.socket"
}

node_idle() {
    local state
    state=$(SLURM_CONF="$1/slurm.conf" sinfo -h -N -o %T)
    [[ "$state" == idle ]]
}

alive() {
    local dir=$1 name pattern
    for name in munged slurmctld slurmd; do
        case $name in
        munged) pattern=$dir/munge/munge.key ;;
        *) pattern=$dir/slurm.conf ;;
        esac
        if ! is_ours "$(pid_of "$dir" $name)" "$pattern"; then
            note "$name exited during start-up"
            tail_logs "$dir"
            return 1
        fi
    done
}

start_cluster() {
    local dir=$1 ports
    require_programs
    mkdir -p -- "$dir"
    dir=$(cd -- "$dir" && pwd)
    [[ -z "$(ls -A -- "$dir")" ]] || die "$dir: not empty (stop the cluster there first)"
    mkdir -p "$dir"/{munge,state,spool,run,log,pids}
    # munged wants search permission for all on every folder above its socket.
    chmod 711 -- "$dir" "$dir/munge"
    printf '%s\n' "$dir"

    dd if=/dev/urandom of="$dir/munge/munge.key" bs=1 count=1024 status=none
    chmod 400 "$dir/munge/munge.key"
    launch "$dir" munged munged --foreground \
        --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
        --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" \
        --seed-file="$dir/munge/munged.seed"
    wait_for "$dir" "$SP_SLURM_START_TIMEOUT" "munged" munge_ok "$dir" || return 1

    read -r -a ports < <(free_ports)
    write_conf "$dir" "${ports[0]}" "${ports[1]}"
    launch "$dir" slurmctld slurmctld -D -f "$dir/slurm.conf"
    wait_for "$dir" "$SP_SLURM_START_TIMEOUT" "slurmctld" \
        env SLURM_CONF="$dir/slurm.conf" scontrol ping || return 1
    launch "$dir" slurmd slurmd -D -f "$dir/slurm.conf"
    wait_for "$dir" "$SP_SLURM_START_TIMEOUT" "the node to be idle" node_idle "$dir" || return 1
    alive "$dir"
}

stop_cluster() {
    local dir=$1 conf rc=0 i jobs pid
    conf=$dir/slurm.conf
    [[ -d "$dir/pids" ]] || return 0
    # Cancel the jobs first: a job step outlives its slurmd.
    if is_ours "$(pid_of "$dir" slurmctld)" "$conf"; then
        jobs=$(SLURM_CONF=$conf squeue -h -o %A 2>/dev/null || true)
        if [[ -n "$jobs" ]]; then
            # shellcheck disable=SC2086
            SLURM_CONF=$conf scancel $jobs 2>/dev/null || true
            for ((i = 0; i < SP_SLURM_STOP_TIMEOUT * 5; i++)); do
                [[ -z "$(SLURM_CONF=$conf squeue -h -o %A 2>/dev/null || true)" ]] && break
                sleep 0.2
            done
        fi
    fi
    for ((i = 0; i < SP_SLURM_STOP_TIMEOUT * 5; i++)); do
        [[ -z "$(stepd_pids "$conf")" ]] && break
        sleep 0.2
    done
    stop_pid slurmd "$(pid_of "$dir" slurmd)" "$conf" || rc=1
    stop_pid slurmctld "$(pid_of "$dir" slurmctld)" "$conf" || rc=1
    for pid in $(stepd_pids "$conf"); do
        stop_pid slurmstepd "$pid" slurmstepd || rc=1
    done
    stop_pid munged "$(pid_of "$dir" munged)" "$dir/munge/munge.key" || rc=1
    return $rc
}

# Folders of earlier `run`s whose script is gone (killed before it could stop
# its cluster): stop what is left there and remove them.
sweep_stale() {
    local d owner
    for d in "${TMPDIR:-/tmp}"/synthpipe-slurm.*; do
        [[ -d "$d" && -f "$d/owner" ]] || continue
        owner=$(cat "$d/owner" 2>/dev/null || true)
        if [[ "$owner" =~ ^[0-9]+$ ]] && kill -0 "$owner" 2>/dev/null &&
            is_ours "$owner" local-cluster.sh; then
            continue
        fi
        note "stopping the cluster left in $d by an earlier run"
        stop_cluster "$d/cluster" || true
        rm -rf -- "$d"
    done
}

cmd_run() {
    local keep=0 top rc=0
    while (($# > 0)); do
        case $1 in
        --keep) keep=1; shift ;;
        --) shift; break ;;
        *) die "run: unexpected '$1' (usage: $prog run [--keep] -- COMMAND...)" ;;
        esac
    done
    (($# > 0)) || die "run: no COMMAND (usage: $prog run [--keep] -- COMMAND...)"
    require_programs
    sweep_stale
    top=$(mktemp -d "${TMPDIR:-/tmp}/synthpipe-slurm.XXXXXX")
    chmod 711 -- "$top"
    printf '%s\n' "$$" >"$top/owner"
    # shellcheck disable=SC2064
    trap "finish '$top' $keep" EXIT
    trap 'exit 130' INT
    trap 'exit 143' TERM
    start_cluster "$top/cluster" >/dev/null || die "the cluster in $top/cluster did not start"
    SP_SLURM_DIR="$top/cluster" SLURM_CONF="$top/cluster/slurm.conf" "$@" || rc=$?
    return $rc
}

finish() {
    local top=$1 keep=$2 rc=$?
    trap - EXIT INT TERM
    stop_cluster "$top/cluster" || rc=$((rc == 0 ? 1 : rc))
    if ((keep)); then
        note "kept $top/cluster"
    else
        rm -rf -- "$top"
    fi
    exit $rc
}

(($# > 0)) || die "usage: $prog run [--keep] -- COMMAND... | start DIR | stop DIR | check"
case $1 in
run)
    shift
    cmd_run "$@"
    ;;
check)
    require_programs
    ;;
start)
    (($# == 2)) || die "usage: $prog start DIR"
    dir=$(start_cluster "$2") || { stop_cluster "$2" || true; die "the cluster in $2 did not start"; }
    printf 'export SLURM_CONF=%s/slurm.conf\n' "$dir"
    ;;
stop)
    (($# == 2)) || die "usage: $prog stop DIR"
    stop_cluster "$(cd -- "$2" && pwd)"
    ;;
*)
    die "unknown command '$1' (usage: $prog run [--keep] -- COMMAND... | start DIR | stop DIR | check)"
    ;;
esac
