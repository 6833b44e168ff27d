# The man page and bash completion of panservo, both read from the built program's own --help
# and that of every subcommand (cmake/Install.cmake runs this at build time).
#   cmake -DPANSERVO=build/panservo -DOUT=DIR [-DHELP2MAN=help2man] -P HelpFiles.cmake
# writes DIR/panservo.bash and, with help2man, DIR/panservo.1.

function(help_of out)
  execute_process(COMMAND ${PANSERVO} ${ARGN} --help RESULT_VARIABLE rc OUTPUT_VARIABLE text
                  ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "panservo ${ARGN} --help failed (${rc}): ${err}")
  endif()
  string(REPLACE "Usage: ${PANSERVO}" "Usage: panservo" text "${text}")
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

# A help text's lines as a list (brackets and semicolons, which lists treat specially, kept as
# <lb>, <rb>, <sc>).
function(lines_of out text)
  string(REPLACE ";" "<sc>" text "${text}")
  string(REPLACE "[" "<lb>" text "${text}")
  string(REPLACE "]" "<rb>" text "${text}")
  string(REPLACE "\n" ";" text "${text}")
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

# The subcommands a help text lists (its "Subcommands:" section).
function(subcommands_of out text)
  set(names)
  set(in FALSE)
  lines_of(lines "${text}")
  foreach(line IN LISTS lines)
    if(line MATCHES "^Subcommands:")
      set(in TRUE)
    elseif(in AND line MATCHES "^  ([a-z][a-z0-9_-]*)( |$)")
      list(APPEND names ${CMAKE_MATCH_1})
    elseif(in AND NOT line MATCHES "^ ")
      set(in FALSE)
    endif()
  endforeach()
  set(${out} ${names} PARENT_SCOPE)
endfunction()

# The options a help text lists: all of them, those that take a value, and for those whose
# value is one of a set (CLI11 shows TYPE:{a,b,c}) "--opt=a|b|c".
function(options_of text all_out value_out choice_out)
  set(all)
  set(value)
  set(choice)
  lines_of(lines "${text}")
  foreach(line IN LISTS lines)
    if(NOT line MATCHES "^  (-[^ ]+)(.*)$")
      continue()
    endif()
    string(REPLACE "," ";" names "${CMAKE_MATCH_1}")
    # The value's type: one space after the names, up to the two that start the description.
    set(type "")
    if(CMAKE_MATCH_2 MATCHES "^ ([^ ].*)$")
      string(REGEX REPLACE "  .*" "" type "${CMAKE_MATCH_1}")
    endif()
    list(APPEND all ${names})
    if(type AND NOT type MATCHES "^(<lb>|Excludes|Needs)")
      list(APPEND value ${names})
      if(type MATCHES "{([^}]*)}")
        string(REPLACE "," "|" set "${CMAKE_MATCH_1}")
        string(REPLACE " " "" set "${set}")
        foreach(n IN LISTS names)
          list(APPEND choice "${n}=${set}")
        endforeach()
      endif()
    endif()
  endforeach()
  set(${all_out} ${all} PARENT_SCOPE)
  set(${value_out} ${value} PARENT_SCOPE)
  set(${choice_out} ${choice} PARENT_SCOPE)
endfunction()

# Roff for a help text kept as it is printed.
function(roff_verbatim out text)
  string(REPLACE "\\" "\\e" text "${text}")
  string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" text "${text}")
  set(${out} ".nf\n${text}.fi\n" PARENT_SCOPE)
endfunction()

help_of(top)
subcommands_of(commands "${top}")
# Every command path: "sim", "sweep", "sweep merge", ...
set(paths "")
set(todo ${commands})
while(todo)
  list(POP_FRONT todo p)
  list(APPEND paths "${p}")
  string(REPLACE " " ";" args "${p}")
  help_of(text ${args})
  string(MAKE_C_IDENTIFIER "${p}" id)
  set(help_${id} "${text}")
  subcommands_of(subs "${text}")
  foreach(s IN LISTS subs)
    list(APPEND todo "${p} ${s}")
  endforeach()
endwhile()

# Bash completion.
options_of("${top}" all value choice)
string(JOIN " " cmds ${commands})
string(JOIN " " opts ${all})
set(cases "    \"\") cmds=\"${cmds}\" opts=\"${opts}\" ;;\n")
set(known "")
foreach(p IN LISTS paths)
  string(MAKE_C_IDENTIFIER "${p}" id)
  options_of("${help_${id}}" all value choice)
  subcommands_of(subs "${help_${id}}")
  string(JOIN " " cmds ${subs})
  string(JOIN " " opts ${all})
  string(JOIN " " vals ${value})
  set(ch "")
  foreach(c IN LISTS choice)
    string(REGEX REPLACE "=.*" "" n "${c}")
    string(REGEX REPLACE "^[^=]*=" "" v "${c}")
    string(REPLACE "|" " " v "${v}")
    string(APPEND ch "      ${n}) COMPREPLY=($(compgen -W \"${v}\" -- \"$cur\")); return ;;\n")
  endforeach()
  string(APPEND cases "    \" ${p}\")\n      cmds=\"${cmds}\" opts=\"${opts}\" values=\"${vals}\"\n")
  if(ch)
    string(APPEND cases "      case $prev in\n${ch}      esac\n")
  endif()
  string(APPEND cases "      ;;\n")
  if(known)
    string(APPEND known "|")
  endif()
  string(APPEND known "\" ${p}\"")
endforeach()
file(WRITE ${OUT}/panservo.bash
"# bash completion for panservo: its subcommands and their options (made from panservo's
# --help by cmake/HelpFiles.cmake; installed as share/bash-completion/completions/panservo).
_panservo() {
  local cur=\${COMP_WORDS[COMP_CWORD]} prev=\${COMP_WORDS[COMP_CWORD-1]}
  local path=\"\" i cmds=\"\" opts=\"\" values=\"\"
  # The subcommand so far: the words that name one, in order.
  for ((i = 1; i < COMP_CWORD; i++)); do
    case \"$path \${COMP_WORDS[i]}\" in
      ${known}) path=\"$path \${COMP_WORDS[i]}\" ;;
    esac
  done
  case $path in
${cases}  esac
  if [[ -n $values && \" $values \" == *\" $prev \"* ]]; then
    compopt -o filenames 2>/dev/null
    COMPREPLY=($(compgen -f -- \"$cur\"))
  elif [[ $cur == -* ]]; then
    COMPREPLY=($(compgen -W \"$opts\" -- \"$cur\"))
  else
    COMPREPLY=($(compgen -W \"$cmds\" -- \"$cur\"))
  fi
}
complete -F _panservo panservo
")

# The man page: help2man's from the top-level --help, with every subcommand's help, the files
# and the environment.
if(HELP2MAN)
  set(inc "[SUBCOMMANDS]\nEach subcommand has its own \\fB\\-\\-help\\fR; as printed:\n")
  foreach(p IN LISTS paths)
    string(MAKE_C_IDENTIFIER "${p}" id)
    roff_verbatim(body "${help_${id}}")
    string(APPEND inc ".SS \"panservo ${p}\"\n${body}")
  endforeach()
  string(APPEND inc
"[FILES]
Found relative to where panservo is installed (the prefix is the folder above \\fIbin/\\fR):
.TP
.I share/panservo/scenes/
the bundled scenes, listed by the GUI's File > Bundled scenes
.TP
.I share/panservo/sweeps/
sweep files, e.g. fig4.toml (the paper's Fig. 4)
.TP
.I share/panservo/baselines/
baselines for \\fBpanservo check\\fR
.TP
.I lib/panservo/libpanservo_video.so, lib/panservo/libpanservo_vision.so
the video encoder and the camera, loaded only when a video or a camera is used
.TP
.I share/doc/panservo/
the documentation (docs/*.md) and the copyright of the bundled files
[ENVIRONMENT]
Overrides only; nothing needs them.
.TP
.B PANSERVO_ASSETS_DIR
a data folder to use instead of share/panservo (scenes/, fonts/, ...)
.TP
.B PANSERVO_VIDEO_MODULE, PANSERVO_VISION_MODULE
the module files to load instead of the installed ones
[EXIT STATUS]
0 success; 2 bad usage or input, refused before any work; 1 a runtime failure;
\\fBcheck\\fR says 1 when something differs and 3 when it could not check.
[SEE ALSO]
The documentation in /usr/share/doc/panservo/ (README.md, docs/).
")
  file(WRITE ${OUT}/panservo.h2m "${inc}")
  execute_process(COMMAND ${HELP2MAN} --no-info --no-discard-stderr
                          --name "visual servo controller of a legged robot with a panning camera"
                          --section 1 --include ${OUT}/panservo.h2m --output ${OUT}/panservo.1
                          ${PANSERVO}
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "help2man failed: ${err}")
  endif()
endif()
