#!/usr/bin/env bash
# Installs vtolpilot on a board over ssh and (re)starts it under systemd.
#
#   tools/deploy.sh HOST [--user U] [--port N] [--config FILE] [--binary FILE] [--arch A]
#                   [--install-libs] [--no-start] [--dry-run]
#
#   HOST          ssh destination (name, address or ssh_config alias; user@host also works)
#   --user U      ssh login; remote commands run through sudo unless U is root
#   --port N      ssh port
#   --config FILE installed as /etc/vtolpilot/vtolpilot.xml, replacing the board's. Without it
#                 config/pandaboard.xml is installed only where the board has no config yet.
#   --binary FILE the vtolpilot binary to install (default build-<arch>/vtolpilot, built with
#                 tools/cross-build.sh <arch> --no-test when missing)
#   --arch A      armhf (default, Pandaboard) or aarch64
#   --install-libs apt-get install on the board the runtime packages of the libraries the
#                 binary links (read with readelf; named by Debian's soname rule)
#   --no-start    install and enable, but do not restart the service
#   --dry-run     print every command without running any (nothing is built, copied or changed)
#
# On the board: the binary goes to /usr/local/bin, the unit to /etc/systemd/system, the sysusers
# file to /etc/sysusers.d (then systemd-sysusers creates the vtolpilot user and groups), the udev
# rule to /etc/udev/rules.d; then daemon-reload, enable, restart.
set -euo pipefail

usage() {
  awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"
  exit "${1:-2}"
}

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
host=""
user=""
port=""
config=""
binary=""
arch=armhf
start=1
dry_run=0
install_libs=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --user) user="$2"; shift 2 ;;
    --port) port="$2"; shift 2 ;;
    --config) config="$2"; shift 2 ;;
    --binary) binary="$2"; shift 2 ;;
    --arch) arch="$2"; shift 2 ;;
    --no-start) start=0; shift ;;
    --install-libs) install_libs=1; shift ;;
    --dry-run) dry_run=1; shift ;;
    -h | --help) usage 0 ;;
    -*) echo "deploy.sh: unknown option '$1'" >&2; usage 2 ;;
    *)
      [[ -z "$host" ]] || { echo "deploy.sh: more than one HOST given" >&2; exit 2; }
      host="$1"; shift ;;
  esac
done
[[ -n "$host" ]] || { echo "deploy.sh: no HOST given" >&2; usage 2; }
case "$arch" in armhf | aarch64) ;; *) echo "deploy.sh: --arch armhf or aarch64" >&2; exit 2 ;; esac

destination="$host"
[[ -n "$user" ]] && destination="$user@$host"
login_user="${user:-}"
[[ -z "$login_user" && "$host" == *@* ]] && login_user="${host%%@*}"
sudo="sudo"
[[ "$login_user" == root ]] && sudo=""

ssh_opts=()
scp_opts=()
[[ -n "$port" ]] && ssh_opts+=(-p "$port") && scp_opts+=(-P "$port")

# POSIX shell quoting (the board's login shell may be dash): plain words stay as they are.
quote() {
  if [[ "$1" =~ ^[A-Za-z0-9_./:@%+=,-]+$ ]]; then
    printf '%s' "$1"
  else
    printf "'%s'" "${1//\'/\'\\\'\'}"
  fi
}
join_quoted() {
  local out="" word
  for word in "$@"; do out+="${out:+ }$(quote "$word")"; done
  printf '%s' "$out"
}
# Prints a command as a shell would read it back, then runs it unless --dry-run.
run() {
  printf '+ %s\n' "$(join_quoted "$@")"
  [[ $dry_run -eq 1 ]] || "$@"
}
# ssh hands the remote shell one string: quote each word so it arrives as the same argv.
remote() { run ssh "${ssh_opts[@]}" "$destination" "$(join_quoted "$@")"; }
remote_root() { remote ${sudo:+"$sudo"} "$@"; }

# --- what to install -------------------------------------------------------------------------
if [[ -z "$binary" ]]; then
  binary="$repo/build-$arch/vtolpilot"
  [[ -x "$binary" ]] || run "$repo/tools/cross-build.sh" "$arch" --no-test
fi
replace_config=1
if [[ -z "$config" ]]; then
  config="$repo/config/pandaboard.xml"
  replace_config=0
fi
unit="$repo/systemd/vtolpilot.service"
sysusers="$repo/systemd/vtolpilot.sysusers"
udev_rule="$repo/systemd/60-vtolpilot.rules"
doc="$repo/docs/deployment.md"
if [[ $dry_run -eq 0 ]]; then
  for f in "$binary" "$config" "$unit" "$sysusers" "$udev_rule"; do
    [[ -f "$f" ]] || { echo "deploy.sh: missing $f" >&2; exit 1; }
  done
fi

# Debian names a library's runtime package after its soname: libNAME.so.V -> libNAMEV, with a
# hyphen when NAME ends in a digit and underscores turned into hyphens (libopencv_core.so.406 ->
# libopencv-core406, libtinyxml2.so.9 -> libtinyxml2-9). The C runtime is on every board.
runtime_packages() {
  local needed so name version
  needed="$(readelf -d "$1" 2>/dev/null | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')" || return 1
  [[ -n "$needed" ]] || return 1
  for so in $needed; do
    case "$so" in libc.so.* | libm.so.* | libgcc_s.so.* | libstdc++.so.* | ld-linux*) continue ;; esac
    [[ "$so" =~ ^lib(.+)\.so\.([0-9]+)$ ]] || { echo "deploy.sh: no package rule for $so" >&2; continue; }
    name="${BASH_REMATCH[1]//_/-}"
    version="${BASH_REMATCH[2]}"
    if [[ "$name" =~ [0-9]$ ]]; then echo "lib$name-$version"; else echo "lib$name$version"; fi
  done
}

# --- copy to a private staging directory on the board ------------------------------------------
staging="/tmp/vtolpilot-deploy.$(date +%Y%m%d%H%M%S).$$"
remote mkdir -m 0700 "$staging"
files=("$binary" "$config" "$unit" "$sysusers" "$udev_rule")
[[ -f "$doc" ]] && files+=("$doc")
run scp "${scp_opts[@]}" "${files[@]}" "$destination:$staging/"

# --- install ------------------------------------------------------------------------------------
if [[ $install_libs -eq 1 ]]; then
  if packages="$(runtime_packages "$binary")"; then
    # shellcheck disable=SC2086 # one package name per word
    remote_root apt-get install -y --no-install-recommends $packages
  elif [[ $dry_run -eq 1 ]]; then
    echo "deploy.sh: $binary is not a dynamic ELF binary yet; would install its libraries here"
  else
    echo "deploy.sh: cannot read the libraries $binary needs" >&2
    exit 1
  fi
fi
s="$staging"
config_name="$(basename "$config")"
# Replaced by rename, so a running daemon keeps its old inode instead of "Text file busy".
remote_root install -m 0755 "$s/$(basename "$binary")" /usr/local/bin/.vtolpilot.new
remote_root mv -f /usr/local/bin/.vtolpilot.new /usr/local/bin/vtolpilot
remote_root install -d -m 0755 /etc/vtolpilot
if [[ $replace_config -eq 1 ]]; then
  remote_root install -m 0644 "$s/$config_name" /etc/vtolpilot/vtolpilot.xml
else
  # A board's tuned config survives redeploys (an explicit --config replaces it); the shipped
  # default stays beside it as vtolpilot.xml.dist to compare against.
  remote_root install -m 0644 "$s/$config_name" /etc/vtolpilot/vtolpilot.xml.dist
  remote_root sh -c "test -e /etc/vtolpilot/vtolpilot.xml || cp /etc/vtolpilot/vtolpilot.xml.dist /etc/vtolpilot/vtolpilot.xml"
fi
remote_root install -D -m 0644 "$s/vtolpilot.sysusers" /etc/sysusers.d/vtolpilot.conf
remote_root install -D -m 0644 "$s/vtolpilot.service" /etc/systemd/system/vtolpilot.service
remote_root install -D -m 0644 "$s/60-vtolpilot.rules" /etc/udev/rules.d/60-vtolpilot.rules
[[ -f "$doc" ]] && remote_root install -D -m 0644 "$s/deployment.md" /usr/local/share/doc/vtolpilot/deployment.md
remote_root systemd-sysusers /etc/sysusers.d/vtolpilot.conf
remote_root udevadm control --reload
remote_root udevadm trigger --subsystem-match=i2c-dev --action=change
remote_root systemctl daemon-reload
remote_root systemctl enable vtolpilot.service
if [[ $start -eq 1 ]]; then
  remote_root systemctl restart vtolpilot.service
  remote_root systemctl --no-pager --lines=20 status vtolpilot.service || true
fi
remote rm -rf "$staging"
if [[ $dry_run -eq 1 ]]; then
  echo "deploy.sh: dry run, nothing was built, copied or changed"
else
  echo "deploy.sh: vtolpilot deployed to $destination"
fi
