#!/usr/bin/env bash
# completion_test.sh CLI SOURCE_DIR
# data/completion/uavsec.bash: its commands and actions are those of `uavsec --help`, and it
# completes commands, actions, each command's options and option values.
set -euo pipefail
cli=$1
script=$2/data/completion/uavsec.bash
fail=0
check() {  # check WHAT EXPECTED ACTUAL
  if [[ $2 != "$3" ]]; then
    echo "FAIL: $1: expected '$2', got '$3'" >&2
    fail=1
  fi
}
# shellcheck source=/dev/null
source "$script"

# The overview's command lines ("  campaign run FILE ...", "  plan [--scenario ..."): a command,
# then an action when the next word is a bare lower-case word.
commands=() campaign=() scenario=()
while read -r command action; do
  [[ " ${commands[*]} " == *" $command "* ]] || commands+=("$command")
  if [[ $action =~ ^[a-z]+$ ]]; then
    [[ $command == campaign ]] && campaign+=("$action")
    [[ $command == scenario ]] && scenario+=("$action")
  fi
done < <("$cli" --help | sed -n '/^commands:/,/^$/p' | sed -nE 's/^  ([a-z]+)( ([^ ]+))?.*/\1 \3/p')
sorted() { tr ' ' '\n' <<<"$*" | sed '/^$/d' | sort | tr '\n' ' '; }
check "commands" "$(sorted "${commands[@]}")" "$(sorted $_uavsec_commands)"
check "campaign actions" "$(sorted "${campaign[@]}")" "$(sorted $_uavsec_actions_campaign)"
check "scenario actions" "$(sorted "${scenario[@]}")" "$(sorted $_uavsec_actions_scenario)"
# Every listed command has a help of its own.
for command in $_uavsec_commands; do
  "$cli" help "$command" >/dev/null || { echo "FAIL: uavsec help $command" >&2; fail=1; }
done
# The value words it offers are those the help names.
evaluate_help=$("$cli" evaluate --help)
for word in double float auto baseline avx2 avx512; do
  [[ $evaluate_help == *"$word"* ]] || { echo "FAIL: '$word' is not in evaluate --help" >&2; fail=1; }
done

complete_line() {  # complete_line WORD... : the completions of the last word
  COMP_WORDS=("$cli" "$@")
  COMP_CWORD=$#
  _uavsec
  ((${#COMPREPLY[@]} == 0)) || printf '%s\n' "${COMPREPLY[@]}" | sort | tr '\n' ' '
}
check "uavsec ev" "evaluate " "$(complete_line ev)"
check "uavsec campaign m" "merge " "$(complete_line campaign m)"
check "uavsec help campaign c" "compare " "$(complete_line help campaign c)"
check "uavsec campaign run --sh" "--shard " "$(complete_line campaign run --sh)"
check "uavsec evaluate --samp" "--samples-per-slot " "$(complete_line evaluate --samp)"
check "uavsec plan --no-" "--no-benchmark-starts " "$(complete_line plan --no-)"
check "uavsec plan --p_u_" "--p_u_avg_dbm --p_u_max_dbm " "$(complete_line plan --p_u_)"
check "uavsec evaluate --precision f" "float " "$(complete_line evaluate x.h5 --precision f)"
check "uavsec plan --algorithm N" "NJ/T NP/T " "$(complete_line plan --algorithm N)"
check "uavsec help --x a" "" "$(complete_line help --x a 2>&1)"
# Another command's options are not offered.
check "uavsec plan --samp" "" "$(complete_line plan --samp)"
# An argument is a path.
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
touch "$dir/design.h5"
check "uavsec evaluate DIR/des" "$dir/design.h5 " "$(complete_line evaluate "$dir/des")"
exit $fail
