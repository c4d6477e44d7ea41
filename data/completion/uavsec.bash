# bash completion for uavsec (installed as share/bash-completion/completions/uavsec).
# Commands, actions and the words of --precision and --isa are listed here
# (tests/cli/completion_test.sh checks them against `uavsec --help` and `uavsec evaluate --help`);
# each command's options and the algorithm names are read from the command's own help.

_uavsec_commands="scenario plan evaluate campaign design info help"
_uavsec_actions_scenario="show"
_uavsec_actions_campaign="run status merge compare"
_uavsec_actions_design="import"

_uavsec() {
  local cur=${COMP_WORDS[COMP_CWORD]} prev=${COMP_WORDS[COMP_CWORD - 1]}
  local program=${COMP_WORDS[0]} command=${COMP_WORDS[1]} action="" actions=""
  COMPREPLY=()
  if ((COMP_CWORD == 1)); then
    mapfile -t COMPREPLY < <(compgen -W "$_uavsec_commands --help --version" -- "$cur")
    return
  fi
  case $command in
    scenario) actions=$_uavsec_actions_scenario ;;
    campaign) actions=$_uavsec_actions_campaign ;;
    design) actions=$_uavsec_actions_design ;;
    help)
      if ((COMP_CWORD == 2)); then
        mapfile -t COMPREPLY < <(compgen -W "${_uavsec_commands/ help/}" -- "$cur")
      elif ((COMP_CWORD == 3)) && [[ ${COMP_WORDS[2]} =~ ^[a-z]+$ ]]; then
        local name="_uavsec_actions_${COMP_WORDS[2]}"
        mapfile -t COMPREPLY < <(compgen -W "${!name-}" -- "$cur")
      fi
      return
      ;;
  esac
  if [[ -n $actions ]]; then
    if ((COMP_CWORD == 2)); then
      mapfile -t COMPREPLY < <(compgen -W "$actions" -- "$cur")
      return
    fi
    action=${COMP_WORDS[2]}
  fi
  # The options this command takes, from its help: lines "  --name ..." or "  -x [ --name ] ...".
  local options
  options=$("$program" "$command" ${action:+"$action"} --help 2>/dev/null |
    sed -nE 's/^  (-[[:alnum:]] \[ )?(--[[:alnum:]_-]+).*/\2/p')
  if [[ $cur == -* ]]; then
    mapfile -t COMPREPLY < <(compgen -W "$options" -- "$cur")
    return
  fi
  case $prev in
    --algorithm)
      # The registry's names, from the help of --algorithm ("P&T, NJ/T, ...").
      local names
      names=$("$program" plan --help 2>/dev/null | sed -nE 's/^  --algorithm arg +//p' |
        sed -e 's/,//g' -e 's/ or / /')
      mapfile -t COMPREPLY < <(compgen -W "$names" -- "$cur")
      return
      ;;
    --precision)
      mapfile -t COMPREPLY < <(compgen -W "double float" -- "$cur")
      return
      ;;
    --isa)
      mapfile -t COMPREPLY < <(compgen -W "auto baseline avx2 avx512" -- "$cur")
      return
      ;;
  esac
  # Files and directories: the arguments and most option values are paths.
  mapfile -t COMPREPLY < <(compgen -f -- "$cur")
}

complete -o filenames -o bashdefault -F _uavsec uavsec
