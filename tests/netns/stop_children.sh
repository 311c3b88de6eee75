# Sourced by the netns test scripts: stop_children PID... sends SIGTERM to our children and gives
# them up to 5 s to leave — waited for, not polled; a watchdog sends SIGKILL to whoever is left.
stop_children() {
  [ $# -gt 0 ] || return 0
  for p in "$@"; do kill -TERM "$p" 2>/dev/null; done
  ( sleep 5; kill -KILL "$@" 2>/dev/null ) >/dev/null 2>&1 & local watchdog=$!
  wait "$@" 2>/dev/null
  kill "$watchdog" 2>/dev/null
}
