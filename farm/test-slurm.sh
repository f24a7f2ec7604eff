#!/bin/bash
# test-slurm.sh - run the farm recipes on a real Slurm cluster of one node.
#
# Usage: farm/test-slurm.sh /absolute/path/to/rt
#
# Installs Slurm 22.05 and MUNGE from Debian when missing (root only), starts a
# private munged + slurmctld + slurmd as children of this script, all files in one
# mktemp -d folder, and submits farm/slurm/render-frames.sbatch (8 tasks) and
# farm/slurm/render-tiles.sbatch (16 tasks) exactly as a user would. Then it checks
# that every task COMPLETED with exit 0:0, merges the tiles, renders the same frames
# and still directly, and compares the images byte for byte. Everything is stopped
# and removed on any exit. Ends with PASS (exit 0), FAIL: reason (exit 1) or SKIP:
# reason (exit 0).
#
# Environment:
#   RT_SKIP_SLURM=1    skip at once
#   RT_SLURM_BENCH=1   benchmark instead: blockmovie frames 0-15 at 640x360, one frame
#                      per array task (then 2 tasks of 8-frame chunks), 2 at a time,
#                      against one direct 2-thread render
#   RT_SLURM_TIMEOUT   seconds to wait for one array (default 300)
set -euo pipefail

export PATH="$PATH:/usr/local/sbin:/usr/sbin:/sbin"
FARM=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO=$(dirname "$FARM")
NODE=farmnode
TIMEOUT=${RT_SLURM_TIMEOUT:-300}

W="" CONF="" MARK="" MUNGED="" CTLD="" SLURMD="" REASON="" STARTED="" POLICY_MADE=0

# --- small helpers -----------------------------------------------------------
now_ms() { local t=${EPOCHREALTIME/[.,]/}; echo $((t / 1000)); }
secs() { printf '%d.%02d' $(($1 / 1000)) $(($1 % 1000 / 10)); }  # ms -> "s.cc"
T0=$(now_ms)
say() { echo "[test-slurm $(secs $(($(now_ms) - T0)))s] $*"; }
timing() { printf 'timing: %-18s %6s s\n' "$1" "$(secs "$2")"; }
skip() { echo "SKIP: $*"; exit 0; }
fail() { REASON=$*; exit 1; }

# Slurm commands always use the private cluster; the marker goes with every process
# we start, so that cleanup can find slurmstepd and the tasks (reparented to PID 1).
# (The daemons are started with the same prefix written out, not through sl: a
# function in the background would be a subshell, and $! its PID, not the daemon's.)
sl() { RT_FARM_TEST_MARK=$MARK SLURM_CONF=$CONF "$@"; }

# Alive = exists and is not a zombie (PID 1 may reap late, so kill -0 is not enough).
alive() { local s; s=$(cat "/proc/$1/stat" 2>/dev/null) || return 1; s=${s##*) }; [ "${s%% *}" != Z ]; }

marked() {  # PIDs of live processes carrying our marker
  local d
  for d in /proc/[0-9]*; do
    grep -qzxF "RT_FARM_TEST_MARK=$MARK" "$d/environ" 2>/dev/null && alive "${d#/proc/}" && echo "${d#/proc/}"
  done
  return 0
}

stop() {  # PID [seconds]: TERM, KILL after the grace time, then reap
  local pid=$1 i
  [ -n "$pid" ] || return 0
  if alive "$pid"; then
    kill -TERM "$pid" 2>/dev/null || true
    for ((i = 0; i < ${2:-10} * 10; i++)); do alive "$pid" || break; sleep 0.1; done
    alive "$pid" && { say "PID $pid ignored TERM, killing"; kill -KILL "$pid" 2>/dev/null || true; }
  fi
  wait "$pid" 2>/dev/null || true
}

# --- install -----------------------------------------------------------------
have_slurm() { command -v slurmctld && command -v slurmd && command -v sbatch && command -v munged; } >/dev/null

install_slurm() {
  local log=$W/apt.log
  export DEBIAN_FRONTEND=noninteractive
  # No package script may start a system-wide service (cleanup removes this file again).
  if [ ! -e /usr/sbin/policy-rc.d ]; then
    POLICY_MADE=1
    printf '#!/bin/sh\nexit 101\n' >/usr/sbin/policy-rc.d && chmod 755 /usr/sbin/policy-rc.d
  fi
  local apt=(apt-get install -y -q --no-install-recommends -o DPkg::Lock::Timeout=300
             slurmctld slurmd slurm-client munge)
  if ! "${apt[@]}" >"$log" 2>&1; then
    apt-get update -q >>"$log" 2>&1 || true
    "${apt[@]}" >>"$log" 2>&1 || { tail -n 20 "$log"; fail "apt-get install of Slurm failed"; }
  fi
  [ "$POLICY_MADE" = 0 ] || { rm -f /usr/sbin/policy-rc.d; POLICY_MADE=0; }
  have_slurm || fail "Slurm commands missing after apt-get install"
}

# --- cluster -----------------------------------------------------------------
port_used() {  # a socket holds local port $1 (IPv4 or IPv6; TIME_WAIT and CLOSE do not count)
  awk -v p="$(printf '%04X' "$1")" 'NR > 1 && $4 != "06" && $4 != "07" { split($2, a, ":"); if (a[2] == p) f = 1 }
    END { exit !f }' \
    /proc/net/tcp /proc/net/tcp6 2>/dev/null
}

pick_ports() {  # sets CTLD_PORT and SLURMD_PORT
  local p=6817 i
  for ((i = 0; i < 100; i++)); do
    if ! port_used "$p" && ! port_used $((p + 1)); then CTLD_PORT=$p SLURMD_PORT=$((p + 1)); return; fi
    p=$((20000 + RANDOM % 30000))
  done
  fail "no two free TCP ports found"
}

write_conf() {
  cat >"$CONF" <<EOF
ClusterName=farmtest
SlurmctldHost=$(hostname -s)(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$W/munge/socket
CommunicationParameters=NoInAddrAny
StateSaveLocation=$W/state
SlurmdSpoolDir=$W/spool/%n
SlurmctldPidFile=$W/slurmctld.pid
SlurmdPidFile=$W/slurmd.pid
SlurmctldLogFile=$W/log/slurmctld.log
SlurmdLogFile=$W/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$W/log/jobcomp.txt
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MinJobAge=3600
MailProg=/bin/true
NodeName=$NODE NodeHostname=$(hostname -s) NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=farm Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
}

start_munged() {
  local i
  mkdir -p "$W/munge" && chmod 755 "$W/munge"   # the socket folder must be o+x
  head -c 1024 /dev/urandom >"$W/munge/key" && chmod 400 "$W/munge/key"
  RT_FARM_TEST_MARK=$MARK munged -F --socket="$W/munge/socket" --key-file="$W/munge/key" \
    --pid-file="$W/munge/pid" --seed-file="$W/munge/seed" --log-file="$W/munge/log" \
    </dev/null >>"$W/munge/log" 2>&1 &
  MUNGED=$!
  for ((i = 0; i < 100; i++)); do [ -S "$W/munge/socket" ] && return; alive "$MUNGED" || break; sleep 0.05; done
  cat "$W/munge/log"; fail "munged did not start"
}

# Start slurmctld, then slurmd; wait for the node to be idle.
# Returns 3 when a port was taken meanwhile (the caller retries with others).
start_slurm() {
  local i state=""
  rm -rf "$W/state" "$W/spool" "$W"/log/slurm*
  mkdir -p "$W/state" "$W/spool/$NODE"
  RT_FARM_TEST_MARK=$MARK SLURM_CONF=$CONF slurmctld -D </dev/null >"$W/log/slurmctld.out" 2>&1 &
  CTLD=$!
  for ((i = 0; i < 200; i++)); do
    grep -qi 'address already in use' "$W/log/slurmctld.out" && break
    alive "$CTLD" || break
    sl timeout 2 scontrol ping 2>/dev/null | grep -q 'is UP' && break
    sleep 0.1
  done
  if ! sl timeout 2 scontrol ping 2>/dev/null | grep -q 'is UP'; then
    stop "$CTLD" 5; CTLD=""
    grep -qi 'address already in use' "$W/log/slurmctld.out" && return 3
    cat "$W/log/slurmctld.out"; fail "slurmctld did not come up"
  fi
  RT_FARM_TEST_MARK=$MARK SLURM_CONF=$CONF slurmd -D -N "$NODE" </dev/null >"$W/log/slurmd.out" 2>&1 &
  SLURMD=$!
  for ((i = 0; i < 200; i++)); do
    state=$(sl sinfo -h -n "$NODE" -o %T 2>/dev/null) || true
    [ "$state" = idle ] && return 0
    alive "$SLURMD" && alive "$CTLD" || break
    grep -qi 'address already in use' "$W"/log/*.out && break
    sleep 0.1
  done
  stop "$SLURMD" 5; stop "$CTLD" 5; SLURMD="" CTLD=""
  grep -qi 'address already in use' "$W"/log/*.out && return 3
  cat "$W"/log/*.out; fail "node not idle (state '$state')"
}

start_cluster() {
  local _ rc
  start_munged
  for _ in 1 2 3; do
    pick_ports; write_conf
    rc=0; start_slurm || rc=$?
    [ "$rc" = 0 ] && { say "cluster up: ports $CTLD_PORT/$SLURMD_PORT, $(nproc) CPUs, folder $W"; return; }
    say "port $CTLD_PORT or $SLURMD_PORT taken meanwhile, retrying"
  done
  fail "Slurm did not start (ports kept clashing)"
}

# Stop everything in order, reap the children, remove the folder. Runs on any exit.
cleanup() {
  local rc=$? t pid i left
  trap - EXIT INT TERM HUP
  set +e
  t=$(now_ms)
  [ "$POLICY_MADE" = 0 ] || rm -f /usr/sbin/policy-rc.d
  if [ -n "$W" ]; then
    if [ -n "$CTLD" ] && alive "$CTLD"; then
      sl scancel --quiet --user="$(id -un)" 2>/dev/null
      for ((i = 0; i < 100; i++)); do [ -z "$(sl squeue -h 2>/dev/null)" ] && break; sleep 0.1; done
    fi
    stop "$SLURMD" 15
    stop "$CTLD" 15
    for pid in $(marked); do
      [ "$pid" = "$MUNGED" ] && continue
      say "killing leftover PID $pid ($(cat "/proc/$pid/comm" 2>/dev/null))"; kill -KILL "$pid" 2>/dev/null
    done
    stop "$MUNGED" 5
    for ((i = 0; i < 50; i++)); do left=$(marked); [ -z "$left" ] && break; sleep 0.1; done
    if [ "$rc" != 0 ] && [ -n "$REASON" ]; then
      for f in "$W"/log/slurmctld.log "$W"/log/slurmd.log; do
        [ -s "$f" ] && { echo "----- last lines of ${f##*/}"; tail -n 15 "$f"; }
      done
    fi
    rm -rf "$W"
    [ -z "$left" ] || { rc=1; REASON="${REASON:+$REASON; }processes left running: $left"; }
    [ ! -e "$W" ] || { rc=1; REASON="${REASON:+$REASON; }could not remove $W"; }
    [ -n "$STARTED" ] && timing stop $(($(now_ms) - t))
  fi
  [ -n "$STARTED" ] && timing "total (no install)" $(($(now_ms) - STARTED))
  if [ "$rc" = 0 ]; then echo PASS; else echo "FAIL: ${REASON:-exit status $rc}"; rc=1; fi
  exit "$rc"
}

# --- jobs --------------------------------------------------------------------
# submit NAME N SCRIPT ARGS...: an N-task array of SCRIPT; waits, checks every task.
submit() {
  local name=$1 n=$2 script=$3 job t line id state code bad=0 done=0
  shift 3
  t=$(now_ms)
  job=$(cd "$REPO" && sl env "RT=$RT" sbatch --parsable --array="0-$((n - 1))" --chdir="$REPO" \
          --output="$W/log/$name-%a.log" "$script" "$@") || fail "sbatch of $name failed"
  job=${job%%;*}
  say "$name: array job $job of $n tasks submitted"
  while [ -n "$(sl squeue -h -j "$job" -t PD,R,CF,CG,S -o %i 2>/dev/null)" ]; do
    alive "$CTLD" || fail "slurmctld died during $name"
    [ $(($(now_ms) - t)) -lt $((TIMEOUT * 1000)) ] || { sl scancel "$job"; fail "$name timed out after ${TIMEOUT}s"; }
    sleep 0.2
  done
  while IFS= read -r line; do
    [[ $line =~ \ ArrayTaskId=([^ ]*) ]] && id=${BASH_REMATCH[1]} || continue
    [[ $line =~ \ JobState=([^ ]*) ]] && state=${BASH_REMATCH[1]}
    [[ $line =~ \ ExitCode=([^ ]*) ]] && code=${BASH_REMATCH[1]}
    if [ "$state" = COMPLETED ] && [ "$code" = 0:0 ]; then
      done=$((done + 1))
    else
      bad=$((bad + 1))
      echo "----- $name task $id: $state, exit $code; its log:"
      tail -n 20 "$W/log/$name-$id.log" 2>/dev/null || true
    fi
  done < <(sl scontrol -o show job "$job")
  timing "array $name" $(($(now_ms) - t))
  [ "$bad" = 0 ] && [ "$done" = "$n" ] || fail "$name: $done of $n tasks completed with exit 0 ($bad failed)"
}

same() {  # same DIR_A DIR_B FILES...: cmp each file; fail on the first difference
  local a=$1 b=$2 f
  shift 2
  for f in "$@"; do
    [ -f "$a/$f" ] || fail "cluster output $f missing"
    [ -f "$b/$f" ] || fail "direct output $f missing"
    cmp -s "$a/$f" "$b/$f" || fail "$f differs between the cluster and the direct render"
  done
}

run_test() {
  local frames=(--width 64 --height 36 --quiet) still=(--width 96 --height 72 --quiet) f list=() t
  submit frames 8 "$FARM/slurm/render-frames.sbatch" scenes/blockmovie.toml 0-7 8 "$W/out/frames" "${frames[@]}"
  submit tiles 16 "$FARM/slurm/render-tiles.sbatch" scenes/chessboard.toml 16 "$W/out/tiles" "${still[@]}"

  t=$(now_ms)
  local tiles=("$W"/out/tiles/*.exr)
  [ "${#tiles[@]}" = 16 ] || fail "expected 16 tiles, found ${#tiles[@]}: $(ls "$W/out/tiles")"
  "$RT" merge --quiet "${tiles[@]}" -o "$W/out/chessboard.png" || fail "rt merge failed (exit $?)"
  (cd "$REPO" &&
    "$RT" render scenes/blockmovie.toml --frames 0-7 -o "$W/direct/frame####.png" "${frames[@]}" &&
    "$RT" render scenes/chessboard.toml -o "$W/direct/chessboard.png" "${still[@]}") ||
    fail "direct render failed"
  for ((f = 0; f < 8; f++)); do list+=("$(printf 'frame%04d.png' "$f")"); done
  local written=("$W"/out/frames/*)
  [ "${#written[@]}" = 8 ] || fail "cluster wrote ${#written[@]} files for 8 frames: ${written[*]##*/}"
  same "$W/out/frames" "$W/direct" "${list[@]}"
  same "$W/out" "$W/direct" chessboard.png
  timing "merge+direct+cmp" $(($(now_ms) - t))
  say "8 frames and the merged 16-tile still are identical to the direct renders"
}

run_bench() {
  local flags=(--width 640 --height 360 --quiet) t farm chunked direct
  say "benchmark: blockmovie frames 0-15 at 640x360, $(nproc) tasks at a time"
  t=$(now_ms)
  (cd "$REPO" && "$RT" render scenes/blockmovie.toml --frames 0-15 --threads 2 -o "$W/direct/frame####.png" "${flags[@]}") ||
    fail "direct render failed"
  direct=$(($(now_ms) - t))
  t=$(now_ms)
  submit bench 16 "$FARM/slurm/render-frames.sbatch" scenes/blockmovie.toml 0-15 16 "$W/out/frames" \
    "${flags[@]}" --threads 1
  farm=$(($(now_ms) - t))
  t=$(now_ms)
  submit chunks 2 "$FARM/slurm/render-frames.sbatch" scenes/blockmovie.toml 0-15 2 "$W/out/chunks" \
    "${flags[@]}" --threads 1
  chunked=$(($(now_ms) - t))
  local list=() f
  for ((f = 0; f < 16; f++)); do list+=("$(printf 'frame%04d.png' "$f")"); done
  same "$W/out/frames" "$W/direct" "${list[@]}"
  same "$W/out/chunks" "$W/direct" "${list[@]}"
  echo "bench: direct (rt render --frames 0-15 --threads 2): $(secs "$direct") s"
  echo "bench: cluster, 16 one-frame tasks x 1 thread, 2 at a time: $(secs "$farm") s"
  echo "bench: cluster, 2 tasks of 8 frames (--chunk auto/2) x 1 thread: $(secs "$chunked") s"
  awk -v c="$farm" -v k="$chunked" -v d="$direct" 'BEGIN {
    printf "bench: one frame a task: cluster/direct = %.2f, overhead %.3f s a frame\n", c / d, (c - d) / 16000
    printf "bench: chunks of 8:      cluster/direct = %.2f, overhead %.3f s a frame\n", k / d, (k - d) / 16000 }'
}

# --- main --------------------------------------------------------------------
main() {
  [ $# = 1 ] || { echo "usage: $0 /absolute/path/to/rt" >&2; exit 2; }
  RT=$1
  [ "${RT_SKIP_SLURM:-0}" = 1 ] && skip "RT_SKIP_SLURM=1"
  [[ $RT = /* ]] || { echo "test-slurm: RT_BINARY must be an absolute path, got '$RT'" >&2; exit 2; }
  [ -x "$RT" ] || { echo "test-slurm: $RT is not an executable file" >&2; exit 2; }
  [ "$(id -u)" = 0 ] || skip "Slurm's slurmd must run as root here"
  have_slurm || command -v apt-get >/dev/null || skip "Slurm is not installed and there is no apt-get"
  trap cleanup EXIT
  trap 'fail "interrupted by SIGINT"' INT
  trap 'fail "interrupted by SIGTERM"' TERM
  trap 'fail "interrupted by SIGHUP"' HUP
  # One folder for everything: apt log, config, munge, state, logs, renders.
  W=$(mktemp -d /tmp/rt-farm-test.XXXXXX) && chmod 755 "$W"
  CONF=$W/slurm.conf MARK=$W
  mkdir -p "$W/log" "$W/out" "$W/direct"
  if ! have_slurm; then
    local t; t=$(now_ms)
    say "installing slurmctld slurmd slurm-client munge"
    install_slurm
    timing install $(($(now_ms) - t))
  fi
  STARTED=$(now_ms)
  start_cluster
  timing start $(($(now_ms) - STARTED))
  if [ "${RT_SLURM_BENCH:-0}" = 1 ]; then run_bench; else run_test; fi
}

main "$@"
