# Reading the machine's own apt sources: sourced by bootstrap.sh and by the set-up tests.
# Every function takes the apt configuration directory (normally /etc/apt) as its first argument,
# so the tests run it over fake directories without root.
#
# Both formats Debian 12 uses are read: one-line entries (sources.list, sources.list.d/*.list:
# `deb [opts] URI SUITE COMPONENT...`) and deb822 stanzas (sources.list.d/*.sources: `Types:`,
# `URIs:`, `Suites:`, `Enabled:`). Files with other endings are ignored, as apt ignores them.

# Prints one line "URI SUITE" for every enabled binary (`deb`) entry, in apt's reading order.
vpt_apt_entries() {
  local apt_dir="$1" f
  local files=()
  [ -f "$apt_dir/sources.list" ] && files+=("$apt_dir/sources.list")
  for f in "$apt_dir"/sources.list.d/*.list "$apt_dir"/sources.list.d/*.sources; do
    [ -f "$f" ] && files+=("$f")
  done
  [ ${#files[@]} -gt 0 ] || return 0
  awk '
    function flush(   i, j, nu, ns, us, ss) {
      if (types ~ /(^|[ \t])deb([ \t]|$)/ && tolower(enabled) != "no") {
        nu = split(uris, us, /[ \t]+/); ns = split(suites, ss, /[ \t]+/)
        for (i = 1; i <= nu; i++) for (j = 1; j <= ns; j++)
          if (us[i] != "" && ss[j] != "") print us[i], ss[j]
      }
      types = ""; uris = ""; suites = ""; enabled = ""; field = ""
    }
    FNR == 1 { if (deb822) flush(); deb822 = (FILENAME ~ /\.sources$/) }
    deb822 && /^[ \t]*#/ { next }            # a comment line does not end a stanza
    { sub(/#.*/, "") }
    !deb822 {
      if ($1 != "deb") next
      i = 2
      if ($i ~ /^\[/) { while (i <= NF && $i !~ /\]$/) i++; i++ }   # skip [options]
      if (i + 1 <= NF) print $i, $(i + 1)
      next
    }
    /^[ \t]*$/ { flush(); next }
    /^[ \t]/ {                                 # continuation of the previous field
      v = $0; sub(/^[ \t]+/, "", v)
      if (field == "uris") uris = uris " " v
      else if (field == "suites") suites = suites " " v
      else if (field == "types") types = types " " v
      next
    }
    {
      key = tolower($0); sub(/:.*/, "", key)
      v = $0; sub(/^[^:]*:[ \t]*/, "", v); sub(/[ \t]+$/, "", v)
      field = key
      if (key == "types") types = v
      else if (key == "uris") uris = v
      else if (key == "suites") suites = v
      else if (key == "enabled") enabled = v
    }
    END { if (deb822) flush() }
  ' "${files[@]}"
}

# Prints the first Debian mirror serving bookworm (the main archive, not the security one).
# Returns 1 with nothing printed when there is none.
vpt_debian_mirror() {
  local uri suite
  while read -r uri suite; do
    case "$suite" in bookworm|bookworm-updates|bookworm-backports) ;; *) continue ;; esac
    case "$uri" in *security*) continue ;; esac
    echo "${uri%/}"
    return 0
  done < <(vpt_apt_entries "$1")
  return 1
}

# Returns 0 when an enabled entry already serves bookworm-backports.
vpt_has_backports() {
  vpt_apt_entries "$1" | awk '$2 == "bookworm-backports" { found = 1 } END { exit !found }'
}

# Prints the one-line entry to add for bookworm-backports, on the machine's own mirror.
# Returns 1 with a message on stderr when no mirror is configured at all.
vpt_backports_entry() {
  local mirror
  if ! mirror=$(vpt_debian_mirror "$1"); then
    echo "no Debian mirror serving bookworm found in $1/sources.list or $1/sources.list.d/*.list" \
         "or *.sources (looked for 'deb URI bookworm' lines and deb822 'URIs:' with" \
         "'Suites: bookworm'); add the backports suite by hand: a line" \
         "'deb <your Debian mirror> bookworm-backports main' in" \
         "$1/sources.list.d/vpt-backports.list, then run apt-get update" >&2
    return 1
  fi
  echo "deb $mirror bookworm-backports main"
}
