# Set-up steps that fail with one line saying which step failed and why: sourced by bootstrap.sh
# and by the set-up tests. The full output of each step is kept in a log under $VPT_LOG_DIR.

VPT_LOG_DIR="${VPT_LOG_DIR:-${TMPDIR:-/tmp}/vpt-bootstrap}"

fail() { echo "bootstrap: $1" >&2; exit 1; }

# step NAME COMMAND...: runs COMMAND with its output in a log; on failure one line says why.
step() {
  local name="$1" log status why
  shift
  mkdir -p "$VPT_LOG_DIR"
  log="$VPT_LOG_DIR/$(printf '%s' "$name" | tr -c 'A-Za-z0-9' '-' | cut -c1-80).log"
  echo "bootstrap: $name"
  "$@" >"$log" 2>&1
  status=$?
  if [ $status != 0 ]; then
    why=$(grep -v '^[[:space:]]*$' "$log" | tail -n 1)
    fail "step '$name' failed (exit $status): ${why:-no output} (full log: $log)"
  fi
}
