#!/bin/sh
# slurm-loopback.sh — a real single-node Slurm on 127.0.0.1, for tests and CI (as root).
#
#   scripts/slurm-loopback.sh start    install slurmctld, slurmd, slurm-client and munge
#                                      from Debian when missing, write /etc/slurm/slurm.conf,
#                                      start munged, slurmctld and slurmd, wait for an idle node
#   scripts/slurm-loopback.sh stop     stop the three daemons by their PID files
#   scripts/slurm-loopback.sh status   exit 0 when the controller answers and the node is up
#
# The configuration follows /work/shared/notes/slurm-on-loopback.md: no systemd, no
# cgroups (proctrack/linuxproc, task/none), no accounting daemon, root as SlurmUser,
# host-name independent (localhost = 127.0.0.1), scheduling every second, requeued jobs
# eligible again after about 6 s (AuthInfo=cred_expire=5). One partition "debug" with
# the machine's CPUs. A slurm.conf that this script did not write is never overwritten.
#
# Exit status: 0 ok, 1 error, 77 Slurm cannot be installed or started here (tests skip).
set -u
CONF=/etc/slurm/slurm.conf
MARK="# written by dilato scripts/slurm-loopback.sh"
RUN=/run/slurm
LIB=/var/lib/slurm
LOG=/var/log/slurm

say() { echo "slurm-loopback: $*" >&2; }
unavailable() { say "$*"; exit 77; }

pid_alive() { [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

node_state() { sinfo -h -n localhost -o %t 2>/dev/null | head -n 1; }

is_up() {
  command -v scontrol > /dev/null 2>&1 || return 1
  scontrol ping 2>/dev/null | grep -q UP || return 1
  case "$(node_state)" in idle* | mix* | alloc* | comp*) return 0 ;; esac
  return 1
}

install_pkgs() {
  missing=""
  for p in slurmctld slurmd slurm-client munge; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
  done
  [ -z "$missing" ] && return 0
  [ "$(id -u)" = 0 ] || unavailable "not root: cannot install$missing"
  command -v apt-get > /dev/null 2>&1 || unavailable "no apt-get: cannot install$missing"
  say "installing$missing"
  export DEBIAN_FRONTEND=noninteractive
  if ! apt-get -o DPkg::Lock::Timeout=300 install -y -qq --no-install-recommends $missing \
       > /tmp/slurm-loopback-apt.log 2>&1; then
    apt-get -o DPkg::Lock::Timeout=300 update -qq >> /tmp/slurm-loopback-apt.log 2>&1
    apt-get -o DPkg::Lock::Timeout=300 install -y -qq --no-install-recommends $missing \
      >> /tmp/slurm-loopback-apt.log 2>&1 || unavailable "apt-get install$missing failed (see /tmp/slurm-loopback-apt.log)"
  fi
}

write_conf() {
  if [ -f "$CONF" ] && ! head -n 1 "$CONF" | grep -q "^$MARK"; then
    say "$CONF exists and was not written by this script: using it as it is"
    return 0
  fi
  cpus=$(nproc 2>/dev/null || echo 1)
  mkdir -p /etc/slurm
  cat > "$CONF.tmp" <<EOF
$MARK (single node on loopback)
ClusterName=dilato
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=cred_expire=5
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MinJobAge=600
StateSaveLocation=$LIB/slurmctld
SlurmdSpoolDir=$LIB/slurmd
SlurmctldPidFile=$RUN/slurmctld.pid
SlurmdPidFile=$RUN/slurmd.pid
SlurmctldLogFile=$LOG/slurmctld.log
SlurmdLogFile=$LOG/slurmd.log
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
  mv "$CONF.tmp" "$CONF"
}

start() {
  if is_up; then say "already up"; return 0; fi
  install_pkgs
  [ "$(id -u)" = 0 ] || unavailable "not root: cannot start the daemons"
  for c in munged slurmctld slurmd sinfo scontrol sbatch; do
    command -v $c > /dev/null 2>&1 || [ -x /usr/sbin/$c ] || unavailable "$c not found after install"
  done
  write_conf
  mkdir -p $RUN $LIB/slurmctld $LIB/slurmd $LOG
  # munge: the package made /etc/munge/munge.key; /run/munge must exist, owned by munge
  if ! pid_alive /run/munge/munged.pid; then
    mkdir -p /run/munge && chown munge:munge /run/munge 2>/dev/null
    chmod 0755 /run/munge
    [ -f /etc/munge/munge.key ] || unavailable "/etc/munge/munge.key missing"
    su -s /bin/sh munge -c /usr/sbin/munged || unavailable "munged did not start"
  fi
  pid_alive $RUN/slurmctld.pid || /usr/sbin/slurmctld || unavailable "slurmctld did not start (see $LOG/slurmctld.log)"
  pid_alive $RUN/slurmd.pid || /usr/sbin/slurmd -N localhost || unavailable "slurmd did not start (see $LOG/slurmd.log)"
  i=0
  while [ $i -lt 60 ]; do
    is_up && { say "up: node localhost $(node_state), partition debug"; return 0; }
    case "$(node_state)" in down* | drain* | drng*) scontrol update NodeName=localhost State=RESUME 2>/dev/null ;; esac
    sleep 0.5
    i=$((i + 1))
  done
  unavailable "daemons started but the node is not idle after 30 s (state '$(node_state)'; see $LOG/)"
}

stop_pid() {
  f=$1
  pid_alive "$f" || return 0
  pid=$(cat "$f")
  kill -TERM "$pid" 2>/dev/null
  i=0
  while kill -0 "$pid" 2>/dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
  kill -0 "$pid" 2>/dev/null && { say "pid $pid ($f) did not stop: SIGKILL"; kill -KILL "$pid" 2>/dev/null; }
  return 0
}

stop() {
  stop_pid $RUN/slurmd.pid
  stop_pid $RUN/slurmctld.pid
  stop_pid /run/munge/munged.pid
  say "stopped"
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  status) if is_up; then say "up ($(node_state))"; exit 0; else say "not up"; exit 1; fi ;;
  *) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
