# The layering, by construction (docs/architecture.md): run as
#   cmake -DROOT=<source dir> -P check_layering.cmake
# and fails, naming the file and the line, when
#   - core/ includes anything but Eigen, the standard library (no files, streams to the console,
#     threads or clocks) and its own headers;
#   - render/ or a plugin includes an app/ header;
#   - app/ includes a plugin's private header (one not under an include/ folder);
#   - a GUI panel (app/gui/panels/) includes gui_app.hpp or sends the simulation a request
#     itself (the scene editor does), or a panel file does not register its panel.
set(errors "")

function(check_files files rule)
  foreach(f ${files})
    file(STRINGS ${f} lines REGEX "^[ \t]*#[ \t]*include")
    foreach(l ${lines})
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*" "" inc "${l}")
      cmake_language(CALL ${rule} "${inc}" bad)
      if(bad)
        file(RELATIVE_PATH rel ${ROOT} ${f})
        set(errors "${errors}\n  ${rel}: #include ${inc}: ${bad}" PARENT_SCOPE)
        set(errors "${errors}\n  ${rel}: #include ${inc}: ${bad}")
      endif()
    endforeach()
  endforeach()
endfunction()

set(forbidden_std fstream iostream cstdio thread mutex atomic condition_variable future
                  filesystem chrono shared_mutex stop_token semaphore barrier latch)
function(core_rule inc out)
  set(bad "")
  if(inc MATCHES "^\"panservo/core/")
  elseif(inc MATCHES "^<Eigen/")
  elseif(inc MATCHES "^<([a-z_]+)>$")
    list(FIND forbidden_std ${CMAKE_MATCH_1} i)
    if(NOT i EQUAL -1)
      set(bad "core/ does no I/O and runs no threads")
    endif()
  else()
    set(bad "core/ may include only Eigen, the standard library and panservo/core")
  endif()
  set(${out} "${bad}" PARENT_SCOPE)
endfunction()

# A rule that refuses the includes matching `forbidden_include`, saying `forbidden_why`.
function(forbid_rule inc out)
  set(bad "")
  if(inc MATCHES "${forbidden_include}")
    set(bad "${forbidden_why}")
  endif()
  set(${out} "${bad}" PARENT_SCOPE)
endfunction()

file(GLOB_RECURSE plugin_headers ${ROOT}/plugins/*.hpp)
set(private_names "")
foreach(h ${plugin_headers})
  if(NOT h MATCHES "/include/")
    get_filename_component(n ${h} NAME)
    list(APPEND private_names ${n})
  endif()
endforeach()
function(app_rule inc out)
  set(bad "")
  if(inc MATCHES "^\"([^\"]+)\"$")
    get_filename_component(n "${CMAKE_MATCH_1}" NAME)
    list(FIND private_names ${n} i)
    if(NOT i EQUAL -1 AND NOT EXISTS ${ROOT}/app/${CMAKE_MATCH_1}
       AND NOT EXISTS ${ROOT}/app/gui/${CMAKE_MATCH_1})
      set(bad "a plugin's private header; use its include/ API")
    endif()
  endif()
  set(${out} "${bad}" PARENT_SCOPE)
endfunction()

file(GLOB_RECURSE core_files ${ROOT}/core/include/*.hpp ${ROOT}/core/src/*.cpp
     ${ROOT}/core/src/*.hpp)
file(GLOB_RECURSE below_files ${ROOT}/render/*.hpp ${ROOT}/render/*.cpp ${ROOT}/plugins/*.hpp
     ${ROOT}/plugins/*.cpp ${ROOT}/core/scene/*.hpp ${ROOT}/core/scene/*.cpp)
file(GLOB_RECURSE app_files ${ROOT}/app/*.hpp ${ROOT}/app/*.cpp)
check_files("${core_files}" core_rule)
set(forbidden_include "panservo/app/")
set(forbidden_why "render/ and plugins/ sit below app/")
check_files("${below_files}" forbid_rule)
check_files("${app_files}" app_rule)

# Panels are parts (docs/gui.md, "Panels"): each sees its context, not the window.
file(GLOB panel_files ${ROOT}/app/gui/panels/*.hpp ${ROOT}/app/gui/panels/*.cpp)
set(forbidden_include "gui_app.hpp")
set(forbidden_why "a panel sees its context (panels/panel.hpp), not GuiApp")
check_files("${panel_files}" forbid_rule)
foreach(f ${panel_files})
  file(READ ${f} text)
  file(RELATIVE_PATH rel ${ROOT} ${f})
  if(text MATCHES "req::")
    set(errors "${errors}\n  ${rel}: sends the simulation a request; ask the scene editor")
  endif()
  if(f MATCHES "_panel\\.cpp$" AND NOT text MATCHES "PANSERVO_PANEL\\(")
    set(errors "${errors}\n  ${rel}: a panel file registers its panel (PANSERVO_PANEL)")
  endif()
endforeach()

if(errors)
  message(FATAL_ERROR "layering broken:${errors}")
endif()
list(LENGTH core_files n1)
list(LENGTH below_files n2)
list(LENGTH app_files n3)
list(LENGTH panel_files n4)
message(STATUS "layering holds: ${n1} core files, ${n2} render/plugin/scene files, ${n3} app files, "
               "${n4} panel files")
