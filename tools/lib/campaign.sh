# Shared by the campaign scripts (tools/*-campaign.sh, tools/montecarlo.sh); sourced, not run.
#
#   campaign_parse "runs seed jobs ..." USAGE_LAST_LINE "$@"
#       --name VALUE sets the shell variable name (dashes become underscores) for every name in
#       the list; a name written flag:NAME takes no value and sets NAME=1. Anything else prints
#       the script's header comment (lines 2..USAGE_LAST_LINE) and exits 2.
#   campaign_sim NAME ARGS...
#       runs `$build/vtolpilot sim ARGS --json --out $out/NAME` into $out/NAME.json, and its wall
#       time in seconds into $out/NAME.wall_s. An unsafe run exits 1: the table shows it, the
#       campaign goes on.
#   campaign_table ARGS... <<'PY' ... PY
#       runs the Python table printer on stdin with tools/lib on its path (campaign.py: stats,
#       load, header, row) and writes its output to $out/table.md as well.

campaign_parse() {
  local names=$1 usage_last=$2
  shift 2
  while [ $# -gt 0 ]; do
    local matched=0 name
    for name in $names; do
      case $name in
        flag:*)
          if [ "$1" = "--${name#flag:}" ]; then
            name=${name#flag:}
            printf -v "${name//-/_}" 1
            shift
            matched=1
            break
          fi ;;
        *)
          if [ "$1" = "--$name" ] && [ $# -ge 2 ]; then
            printf -v "${name//-/_}" '%s' "$2"
            shift 2
            matched=1
            break
          fi ;;
      esac
    done
    if [ $matched = 0 ]; then
      sed -n "2,${usage_last}p" "$0"
      exit 2
    fi
  done
}

campaign_sim() {
  local name=$1 start
  shift
  echo "== $name: $runs runs from seed $seed" >&2
  start=$(date +%s)
  "$build/vtolpilot" sim "$@" --json --out "$out/$name" >"$out/$name.json" || true
  echo "$(($(date +%s) - start))" >"$out/$name.wall_s"
}

campaign_table() {
  PYTHONPATH="$(dirname "${BASH_SOURCE[0]}")" /usr/bin/python3 - "$@" | tee "$out/table.md"
}
