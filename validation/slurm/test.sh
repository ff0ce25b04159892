#!/usr/bin/env bash
# Opt-in end-to-end test of the Slurm scripts on a real one-node Slurm cluster on this
# machine (not run by .ci/run; as root; Debian 12). It
#   1. installs Debian's slurm-wlm and munge if they are missing;
#   2. builds milank (cargo build --release);
#   3. writes a private munge key and slurm.conf in a fresh temporary directory and
#   4. starts munged, slurmctld and slurmd from it (own socket and ports; /etc is not
#      touched), and waits for the node to be idle;
#   5. submits validation/sweeps/kepler62_f_quick.toml (over 2 Myr) as 3 shards with submit.sh (job array
#      + dependent merge job); while the shards run, requeues task 1 from outside (scontrol
#      requeue: SIGTERM, as on preemption) and sends task 2 the time-limit warning (SIGUSR1:
#      it stops milank and requeues itself), and checks that both ran again and finished;
#   6. after the merge job, runs the same sweep on this machine with `milank sweep` and
#      checks that the two points.csv are byte-identical (cmp);
#   7. submits the Mars ensemble (mars_ensemble.sbatch: a small job array, 3 members over
#      0.1 Myr, and its dependent --collect job) and checks every member's Mars.csv and the
#      ensemble's spread.csv against mars_ensemble.py run on this machine (cmp).
# Prints PASS or FAIL with timings; stops every daemon it started, whatever happens. Slurm
# not starting is a FAIL. About 30 s once milank is built (README.md here).
#
# Environment (all optional):
#   MILANK_BIN                 test this binary instead of building the repository's
#   MILANK_SLURM_SWEEP         sweep file (default validation/sweeps/kepler62_f_quick.toml
#                              over 2 Myr, so that its shards run long enough to interrupt)
#   MILANK_SLURM_SHARDS        number of shards (default 3)
#   MILANK_SLURM_REQUEUE_CHECK 0 to skip the two interruptions of step 5 (default 1)
#   MILANK_SLURM_POKE_AFTER    whole seconds to let a shard run before it is interrupted (0)
#   MILANK_SLURM_TIMEOUT       seconds to wait for the jobs (default 1800)
#   MILANK_SLURM_KEEP          1 to keep the temporary directory after a PASS (always kept
#                              after a FAIL, for its logs)
#   MILANK_SLURM_PORT          first TCP port to try for slurmctld (default 16817)
#   MILANK_SLURM_MARS          0 to skip step 7 (default 1)
#   MILANK_SLURM_MARS_MEMBERS  perturbed Mars members in step 7 (default 2)
#   MILANK_SLURM_MARS_MYR      their span, Myr (default 0.1)
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
here=$repo/validation/slurm
sweep=${MILANK_SLURM_SWEEP:-}
shards=${MILANK_SLURM_SHARDS:-3}
requeue_check=${MILANK_SLURM_REQUEUE_CHECK:-1}
timeout_s=${MILANK_SLURM_TIMEOUT:-1800}
t0=$(date +%s)
work=
started=() # "name pidfile" of each daemon this script started

say() { echo "[test.sh +$(($(date +%s) - t0))s] $*"; }
fail() {
    say "FAIL: $*"
    [[ -z $work ]] || say "logs kept in $work (slurm: $work/log, jobs: $work/cluster/logs)"
    exit 1
}
fail_slurm() { fail "Slurm could not be started: $*. The test was NOT run."; }

# --- stopping what we started --------------------------------------------------------------
pid_of() { [[ -s $1 ]] && cat "$1"; }
stop_pid() { # stop_pid NAME PID: SIGTERM, wait up to 15 s, then SIGKILL
    local name=$1 pid=$2 i
    kill -0 "$pid" 2>/dev/null || return 0
    kill -TERM "$pid" 2>/dev/null || true
    for ((i = 0; i < 30; i++)); do
        kill -0 "$pid" 2>/dev/null || return 0
        sleep 0.5
    done
    echo "[test.sh] $name (pid $pid) did not stop on SIGTERM; sending SIGKILL"
    kill -KILL "$pid" 2>/dev/null || true
}
cleanup() {
    local status=$? i entry name pid
    trap - EXIT INT TERM
    if [[ -n $work && -n ${SLURM_CONF:-} ]] && pid_of "$work/run/slurmctld.pid" >/dev/null; then
        # Cancel our jobs and let slurmd's step daemons finish before slurmd goes.
        scancel --full --user=root 2>/dev/null || true
        for ((i = 0; i < 60; i++)); do
            [[ -z $(squeue -h -o %i 2>/dev/null) ]] && break
            sleep 0.5
        done
    fi
    local stopped=()
    for ((i = ${#started[@]} - 1; i >= 0; i--)); do
        entry=${started[i]}
        name=${entry%% *}
        pid=$(pid_of "${entry#* }") || continue
        kill -0 "$pid" 2>/dev/null || continue
        stop_pid "$name" "$pid"
        stopped+=("$name (pid $pid)")
    done
    ((${#stopped[@]} == 0)) || echo "[test.sh] stopped what it started: ${stopped[*]}"
    if [[ -n $work ]]; then
        # Job processes that outlived slurmd (none expected): their command lines name this
        # run's own directory, so they are this run's.
        local leftover
        leftover=$(pgrep -f -- "$work/" | grep -vx "$$" | paste -sd ' ' || true)
        if [[ -n $leftover ]]; then
            echo "[test.sh] killing processes of this run still running: $leftover"
            # shellcheck disable=SC2086 # a list of pids
            kill -KILL $leftover 2>/dev/null || true
        fi
    fi
    if ((status == 0)) && [[ -n $work && ${MILANK_SLURM_KEEP:-0} != 1 ]]; then
        rm -rf "$work"
    fi
    exit "$status"
}
trap cleanup EXIT
trap 'say "interrupted${work:+; logs kept in $work}"; exit 130' INT TERM

[[ $(id -u) == 0 ]] || fail "run as root (it installs packages and starts the Slurm daemons)"
[[ -z $sweep || -f $sweep ]] || fail "no sweep file $sweep"
[[ $shards =~ ^[1-9][0-9]*$ ]] || fail "MILANK_SLURM_SHARDS = '$shards', must be an integer >= 1"

# --- 1. packages ---------------------------------------------------------------------------
missing=()
for p in slurm-wlm munge; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]})); then
    say "installing ${missing[*]} (apt-get)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >/dev/null || fail_slurm "apt-get update failed"
    apt-get install -y -q slurm-wlm munge >/dev/null || fail_slurm "apt-get install slurm-wlm munge failed"
fi
for c in munged mungekey slurmctld slurmd sbatch squeue sinfo scontrol scancel; do
    command -v "$c" >/dev/null || fail_slurm "$c not found after installing slurm-wlm and munge"
done
say "slurm-wlm $(dpkg-query -W -f='${Version}' slurm-wlm), munge $(dpkg-query -W -f='${Version}' munge)"

# --- 2. milank -----------------------------------------------------------------------------
if [[ -n ${MILANK_BIN:-} ]]; then
    bin=$(realpath "$MILANK_BIN")
    [[ -x $bin ]] || fail "MILANK_BIN = '$MILANK_BIN' is not executable"
    say "testing MILANK_BIN=$bin (not a build of this repository)"
else
    command -v cargo >/dev/null || fail "cargo not found (needed to build milank)"
    say "building milank (cargo build --release)"
    (cd "$repo" && cargo build --release --quiet) || fail "cargo build --release failed"
    bin=$repo/target/release/milank
fi

# --- 3. configuration ----------------------------------------------------------------------
work=$(mktemp -d /tmp/milank-slurm.XXXXXX)
if [[ -z $sweep ]]; then
    # kepler62_f_quick.toml over 2 Myr instead of 0.1 Myr: a shard lasts a few seconds, long
    # enough to be interrupted while it runs (over 0.1 Myr a shard takes ~0.1 s).
    sweep=$work/kepler62_f_slurm.toml
    sed -e "s|^base = .*|base = \"$repo/validation/cases/kepler62_A.toml\"|" \
        -e 's|^"run.years" = .*|"run.years" = 2.0e6|' \
        "$repo/validation/sweeps/kepler62_f_quick.toml" >"$sweep"
    grep -q '^"run.years" = 2.0e6' "$sweep" || fail "could not write the test sweep $sweep"
fi
# munged wants its socket directory searchable by all and its key directory private.
chmod 755 "$work"
mkdir -p "$work/run" "$work/log" "$work/state/ctld" "$work/state/d" "$work/munge"
chmod 755 "$work/run"
chmod 700 "$work/munge"
mungekey --create --keyfile="$work/munge/munge.key" || fail_slurm "mungekey --create failed"

port_free() { ! ss -Hltn "sport = :$1" 2>/dev/null | grep -q .; }
port=${MILANK_SLURM_PORT:-16817}
until port_free "$port" && port_free $((port + 1)); do
    port=$((port + 2))
    ((port < ${MILANK_SLURM_PORT:-16817} + 100)) || fail_slurm "no two free TCP ports found"
done

node=$(hostname -s)
cpus=$(nproc)
mem_mb=$(($(awk '/^MemTotal:/ {print $2}' /proc/meminfo) * 95 / 102400))
: >"$work/plugstack.conf"
cat >"$work/slurm.conf" <<EOF
# One-node test cluster written by validation/slurm/test.sh (everything under $work).
ClusterName=milanktest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
# cred_expire is also how long a requeued job waits before it may start again (default 120 s).
AuthInfo=socket=$work/run/munge.sock,cred_expire=10
StateSaveLocation=$work/state/ctld
SlurmdSpoolDir=$work/state/d
SlurmctldPidFile=$work/run/slurmctld.pid
SlurmdPidFile=$work/run/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$work/plugstack.conf
MailProg=/bin/true
# No cgroups: plain process tracking, no task binding, no accounting daemon.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
# Look for startable jobs every few seconds (defaults 60 s and 30 s), e.g. a requeued task.
SchedulerParameters=sched_interval=5,bf_interval=5
ReturnToService=2
JobRequeue=1
# Keep finished jobs visible to scontrol for an hour (there is no accounting to ask).
MinJobAge=3600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=milank Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$work/slurm.conf
say "cluster config $SLURM_CONF: node $node, $cpus CPUs, ${mem_mb} MB, ports $port/$((port + 1))"

# --- 4. daemons ----------------------------------------------------------------------------
start_daemon() { # start_daemon NAME PIDFILE COMMAND...: the command daemonises itself
    local name=$1 pidfile=$2 i
    shift 2
    started+=("$name $pidfile")
    "$@" || fail_slurm "$name did not start ($*); see $work/log and $work/munge"
    for ((i = 0; i < 40; i++)); do
        [[ -s $pidfile ]] && kill -0 "$(cat "$pidfile")" 2>/dev/null && return 0
        sleep 0.25
    done
    fail_slurm "$name exited after starting; see its log in $work/log or $work/munge"
}
start_daemon munged "$work/run/munged.pid" munged --socket="$work/run/munge.sock" \
    --key-file="$work/munge/munge.key" --pid-file="$work/run/munged.pid" \
    --seed-file="$work/munge/munged.seed" --log-file="$work/munge/munged.log"
munge -n -S "$work/run/munge.sock" | unmunge -S "$work/run/munge.sock" >/dev/null ||
    fail_slurm "munge credentials do not round-trip through munged"
start_daemon slurmctld "$work/run/slurmctld.pid" slurmctld -f "$SLURM_CONF"
start_daemon slurmd "$work/run/slurmd.pid" slurmd -f "$SLURM_CONF"
state=
for ((i = 0; i < 120; i++)); do
    state=$(sinfo -h -N -n "$node" -o %T 2>/dev/null || true)
    [[ $state == idle ]] && break
    sleep 0.5
done
[[ $state == idle ]] || {
    tail -n 20 "$work/log/slurmctld.log" "$work/log/slurmd.log" 2>/dev/null || true
    fail_slurm "node $node is '${state:-not reported}' after 60 s, not idle"
}
say "Slurm is up: slurmctld pid $(cat "$work/run/slurmctld.pid"), slurmd pid $(cat "$work/run/slurmd.pid"), node $node idle"

# --- 5. the sweep on the cluster -----------------------------------------------------------
job_field() { # job_field JOB FIELD: FIELD of `scontrol show job JOB` (first record)
    scontrol -o show job "$1" 2>/dev/null | head -n 1 | grep -o "\b$2=[^ ]*" | head -n 1 | cut -d= -f2-
}
cluster_out=$work/cluster
t_submit=$(date +%s)
ids=$("$here/submit.sh" --sweep "$sweep" --out "$cluster_out" --shards "$shards" \
    --milank "$bin" --time 30:00 --merge-time 10:00 -- --partition=milank) ||
    fail "submit.sh failed"
array_job=$(sed -n 's/^array_job=//p' <<<"$ids")
merge_job=$(sed -n 's/^merge_job=//p' <<<"$ids")
[[ -n $array_job && -n $merge_job ]] || fail "submit.sh printed no job ids: $ids"
say "submitted: array job $array_job ($shards shards), merge job $merge_job (afterok:$array_job)"

# Interrupt running shards so that they resume: task 1 is requeued from outside (scontrol
# requeue: SIGTERM, as on preemption), task 2 gets the time-limit warning (SIGUSR1 to its
# batch script), each as soon as milank has created its shard directory (plus
# MILANK_SLURM_POKE_AFTER s). A poke is reported as made or not made.
poke_after_s=${MILANK_SLURM_POKE_AFTER:-0}
[[ $poke_after_s =~ ^[0-9]+$ ]] || fail "MILANK_SLURM_POKE_AFTER = '$poke_after_s', must be whole seconds"
poked=()
pokes() {
    local -A how=([1]=requeue [2]=usr1) seen_us=() finished=()
    local i t st task
    ((shards >= 2)) || unset 'how[2]'
    for ((t = 0; t < 3000 && ${#finished[@]} < ${#how[@]}; t++)); do
        for i in "${!how[@]}"; do
            [[ -z ${finished[$i]:-} ]] || continue
            task=${array_job}_$i
            st=$(job_field "$task" JobState)
            case $st in
                PENDING | CONFIGURING | "") continue ;;
                RUNNING)
                    # Allocated is not yet started: wait for the batch script's first line and
                    # for milank to have created the shard directory.
                    grep -q "^sweep.sbatch: task $task .* restart 0$" "$cluster_out/logs/shard-$i.out" \
                        2>/dev/null || continue
                    [[ -d $cluster_out/shard-$i ]] || continue
                    seen_us[$i]=${seen_us[$i]:-${EPOCHREALTIME/./}}
                    ;;
                *)
                    say "requeue check ($task, ${how[$i]}) not made: the task is $st, not running"
                    finished[$i]=1
                    continue
                    ;;
            esac
            ((${EPOCHREALTIME/./} - seen_us[$i] >= poke_after_s * 1000000)) || continue
            if [[ ${how[$i]} == requeue ]]; then
                say "requeueing running task $task from outside (scontrol requeue)"
                scontrol requeue "$task" || fail "scontrol requeue $task failed"
            else
                say "sending running task $task the time-limit warning (SIGUSR1 to its batch script)"
                scancel --batch --signal=USR1 "$task" || fail "scancel --signal=USR1 $task failed"
            fi
            poked+=("$i:${how[$i]}")
            finished[$i]=1
        done
        sleep 0.2
    done
}
[[ $requeue_check != 1 ]] || pokes

merge_state=
while :; do
    merge_state=$(job_field "$merge_job" JobState)
    case $merge_state in
        COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | BOOT_FAIL | DEADLINE | PREEMPTED) break ;;
    esac
    (($(date +%s) - t_submit < timeout_s)) || fail "merge job $merge_job still ${merge_state:-unknown} after $timeout_s s"
    sleep 2
done
t_cluster=$(($(date +%s) - t_submit))
say "array tasks:"
scontrol -o show job "$array_job" | while read -r line; do
    f() { grep -o "\b$1=[^ ]*" <<<"$line" | head -n 1 | cut -d= -f2-; }
    echo "    task $(f ArrayTaskId): $(f JobState), exit $(f ExitCode), restarts $(f Restarts), run time $(f RunTime)"
done
say "merge job $merge_job: $merge_state, exit $(job_field "$merge_job" ExitCode) ($t_cluster s from submission)"
if [[ $merge_state != COMPLETED ]]; then
    tail -n 15 "$cluster_out"/logs/*.out 2>/dev/null || true
    [[ $merge_state != CANCELLED ]] || say "(the merge job is cancelled when a shard fails: --kill-on-invalid-dep)"
    fail "merge job $merge_job ended $merge_state"
fi
for entry in "${poked[@]}"; do
    task=${array_job}_${entry%%:*}
    restarts=$(job_field "$task" Restarts)
    log=$cluster_out/logs/shard-${entry%%:*}.out
    line_of() { # line_of PATTERN: first line number of PATTERN in $log, or 999999
        local l
        l=$(grep -n -m1 "$1" "$log" | cut -d: -f1)
        echo "${l:-999999}"
    }
    if [[ ${restarts:-0} -lt 1 ]] &&
        (($(line_of "^sweep.sbatch: shard .* finished") < $(line_of "^sweep.sbatch: SIG"))); then
        say "requeue check ($task, ${entry#*:}) NOT MADE: the shard had finished before the signal reached it" \
            "(a longer MILANK_SLURM_SWEEP, or MILANK_SLURM_POKE_AFTER=0, makes it)"
        continue
    fi
    [[ ${restarts:-0} -ge 1 ]] || fail "task $task was interrupted (${entry#*:}) but never restarted"
    say "task $task (${entry#*:}) restarted $restarts time(s) and finished $(job_field "$task" JobState); its log:"
    grep -E '^(sweep.sbatch|milank):' "$cluster_out/logs/shard-${entry%%:*}.out" | sed 's/^/    /'
done

# --- 6. the same sweep on one machine, and the comparison ----------------------------------
say "running the same sweep on this machine: milank sweep $(basename "$sweep") --out $work/single"
t_single0=$(date +%s)
"$bin" sweep "$sweep" --out "$work/single" --quiet || fail "one-machine milank sweep exited $?"
t_single=$(($(date +%s) - t_single0))
a=$cluster_out/merged/points.csv
b=$work/single/points.csv
[[ -s $a ]] || fail "no merged $a"
[[ -s $b ]] || fail "no $b"
if ! cmp "$a" "$b"; then
    diff <(head -n 5 "$a") <(head -n 5 "$b") || true
    fail "merged points.csv of $shards Slurm shards differs from the one-machine run"
fi
say "sweep: $a ($(($(wc -l <"$a") - 1)) points, sha256 $(sha256sum "$a" | cut -c1-16)) is byte-identical" \
    "to the one-machine run; cluster $t_cluster s ($shards shards), one machine $t_single s"

# --- 7. the Mars ensemble as a job array + collect job, against one machine -----------------
# mars_ensemble.sbatch as its header says to submit it, small: MILANK_SLURM_MARS_MEMBERS
# perturbed members + the nominal one over MILANK_SLURM_MARS_MYR Myr, then the --collect job;
# each member's Mars.csv and spread.csv must be byte-identical to mars_ensemble.py run on
# this machine with the same members and seed.
if [[ ${MILANK_SLURM_MARS:-1} == 1 ]]; then
    mars_members=${MILANK_SLURM_MARS_MEMBERS:-2}
    mars_myr=${MILANK_SLURM_MARS_MYR:-0.1}
    mars_out=$work/mars_cluster
    mkdir -p "$mars_out/logs"
    t_mars0=$(date +%s)
    mars_job=$(cd "$repo" && sbatch --parsable --array=0-"$mars_members" --time=30:00 \
        --partition=milank --output="$mars_out/logs/member-%a.out" \
        --export=ALL,MILANK_BIN="$bin",MARS_OUT="$mars_out",MARS_MEMBERS="$mars_members",MARS_MYR="$mars_myr" \
        "$here/mars_ensemble.sbatch") || fail "sbatch mars_ensemble.sbatch failed"
    collect_job=$(cd "$repo" && sbatch --parsable --dependency=afterok:"$mars_job" --kill-on-invalid-dep=yes \
        --time=10:00 --partition=milank --output="$mars_out/logs/collect.out" --wrap \
        "python3 $repo/validation/ensembles/mars_ensemble.py --collect --out $mars_out --members $mars_members --myr $mars_myr") ||
        fail "sbatch of the collect job failed"
    say "submitted: Mars array job $mars_job (members 0..$mars_members, $mars_myr Myr), collect job $collect_job"
    while :; do
        st=$(job_field "$collect_job" JobState)
        case $st in
            COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | BOOT_FAIL | DEADLINE | PREEMPTED) break ;;
        esac
        (($(date +%s) - t_mars0 < timeout_s)) || fail "collect job $collect_job still ${st:-unknown} after $timeout_s s"
        sleep 2
    done
    t_mars=$(($(date +%s) - t_mars0))
    scontrol -o show job "$mars_job" | while read -r line; do
        f() { grep -o "\b$1=[^ ]*" <<<"$line" | head -n 1 | cut -d= -f2-; }
        echo "    member $(f ArrayTaskId): $(f JobState), exit $(f ExitCode), run time $(f RunTime)"
    done
    if [[ $st != COMPLETED ]]; then
        tail -n 15 "$mars_out"/logs/*.out 2>/dev/null || true
        fail "Mars collect job $collect_job ended $st"
    fi
    say "Mars ensemble on the cluster: $t_mars s; running it on this machine"
    mars_local=$work/mars_local
    python3 "$repo/validation/ensembles/mars_ensemble.py" --members "$mars_members" --myr "$mars_myr" \
        --out "$mars_local" --milank "$bin" >"$work/mars_local.log" 2>&1 ||
        fail "one-machine mars_ensemble.py exited $? (log $work/mars_local.log)"
    for ((k = 0; k <= mars_members; k++)); do
        cmp "$mars_out/member_$k/run/Mars.csv" "$mars_local/member_$k/run/Mars.csv" ||
            fail "member $k: Mars.csv of the Slurm task differs from the one-machine run"
    done
    cmp "$mars_out/spread.csv" "$mars_local/spread.csv" ||
        fail "spread.csv of the collect job differs from the one-machine run"
    say "Mars ensemble: the $((mars_members + 1)) members' Mars.csv and spread.csv are byte-identical to the one-machine run"
fi
say "PASS: whole test $(($(date +%s) - t0)) s"
