# Sourced by the example scripts: sets `mbgen` to the mbgen binary, $MBGEN if set, else the
# build tree's build/cli/mbgen, else mbgen on PATH; exits naming the script if there is none.
# Usage: source "$root/examples/find_mbgen.sh" SCRIPT_NAME   (with $root the project's root)
if [[ -n "${MBGEN:-}" ]]; then
  mbgen="$MBGEN"
elif [[ -x "$root/build/cli/mbgen" ]]; then
  mbgen="$root/build/cli/mbgen"
else
  mbgen="$(command -v mbgen || true)"
fi
if [[ -z "$mbgen" || ! -x "$mbgen" ]]; then
  echo "$1: no mbgen binary (build it, or set MBGEN=/path/to/mbgen)" >&2
  exit 1
fi
