# Installing panservo (docs/install.md): the layout every command finds its files by
# (core/scene/include/panservo/scene/locate.hpp), cmake --install's rules, the CMake package and
# pkg-config files for a robot's own build, the man page, bash completion, and the Debian
# packages (CPack). Included from the top level before the targets; the rules are made at the
# end of the top level (cmake_language(DEFER)), when every target exists.
include(GNUInstallDirs)

# The layout, relative to the prefix; compiled into the scene layer (locate.cpp).
set(PANSERVO_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/panservo CACHE STRING
    "Scenes, sweeps, baselines (and the bundled font), relative to the prefix")
set(PANSERVO_INSTALL_MODULEDIR lib/panservo CACHE STRING
    "The modules libpanservo_video.so and libpanservo_vision.so, relative to the prefix")
set(PANSERVO_PYTHON_DIR lib/python3/dist-packages CACHE STRING
    "Where cmake --install puts the panservo package, relative to the prefix")
set(PANSERVO_SYSTEM_FONT /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf CACHE FILEPATH
    "DejaVu Sans of Debian's fonts-dejavu-core, used when no bundled copy is installed")
option(PANSERVO_INSTALL_FONT
       "cmake --install bundles DejaVu Sans (the Debian package depends on fonts-dejavu-core)" ON)
set(PANSERVO_MAINTAINER "panservo maintainers <maintainers@panservo.invalid>" CACHE STRING
    "The Debian packages' Maintainer field")

# The targets of this project that `targets` need to link, themselves first, dependents before
# their dependencies (the order of a static link line).
function(panservo_link_closure out)
  set(todo ${ARGN})
  set(done)
  while(todo)
    list(POP_FRONT todo t)
    if(t IN_LIST done)
      continue()
    endif()
    list(APPEND done ${t})
    get_target_property(libs ${t} LINK_LIBRARIES)
    get_target_property(ilibs ${t} INTERFACE_LINK_LIBRARIES)
    foreach(l IN LISTS libs ilibs)
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" l "${l}")
      if(l MATCHES "^panservo_" AND TARGET ${l})
        list(APPEND todo ${l})
      endif()
    endforeach()
  endwhile()
  set(${out} ${done} PARENT_SCOPE)
endfunction()

# A library for other projects: its archive, its headers (the include folders it gives in this
# tree), in the export set as panservo::<name without panservo_>.
function(panservo_install_library t)
  install(TARGETS ${t} EXPORT panservoTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          COMPONENT dev)
  string(REGEX REPLACE "^panservo_" "" name ${t})
  set_target_properties(${t} PROPERTIES EXPORT_NAME ${name})
  get_target_property(dirs ${t} INTERFACE_INCLUDE_DIRECTORIES)
  set(iface)
  foreach(d IN LISTS dirs)
    # A target may give its folders as $<BUILD_INTERFACE:dir> and $<INSTALL_INTERFACE:...>:
    # the build folder's headers are installed, the install interface is the one added below.
    if(d MATCHES "^\\$<INSTALL_INTERFACE:")
      continue()
    endif()
    string(REGEX REPLACE "^\\$<BUILD_INTERFACE:(.*)>$" "\\1" d "${d}")
    if(IS_ABSOLUTE "${d}" AND (d MATCHES "^${PROJECT_SOURCE_DIR}/" OR d MATCHES "^${PROJECT_BINARY_DIR}/"))
      install(DIRECTORY ${d}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev
              FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
      list(APPEND iface "$<BUILD_INTERFACE:${d}>")
    elseif(d)
      list(APPEND iface "${d}")
    endif()
  endforeach()
  list(APPEND iface "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
  set_target_properties(${t} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${iface}")
endfunction()

# <libdir>/pkgconfig/<name>.pc: the archives of `targets` and what they link, relocatable.
function(panservo_pkg_config name description requires)
  panservo_link_closure(libs ${ARGN})
  set(flags)
  foreach(l IN LISTS libs)
    string(APPEND flags " -l${l}")
  endforeach()
  file(RELATIVE_PATH up /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
  set(pc ${PROJECT_BINARY_DIR}/install/${name}.pc)
  file(WRITE ${pc}
       "prefix=\${pcfiledir}/${up}\nlibdir=\${prefix}/${CMAKE_INSTALL_LIBDIR}\n"
       "includedir=\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}\n\n"
       "Name: ${name}\nDescription: ${description}\nVersion: ${PROJECT_VERSION}\n"
       "Requires: ${requires}\nCflags: -I\${includedir}\nLibs: -L\${libdir}${flags}\n")
  install(FILES ${pc} DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)
endfunction()

function(panservo_install_rules)
  set(src ${PROJECT_SOURCE_DIR})
  # The robot-side libraries: the core, and the robot's link library when it is built.
  set(libs panservo_core)
  if(TARGET panservo_robot)
    list(APPEND libs panservo_robot)
  endif()
  panservo_link_closure(exported ${libs})
  foreach(t IN LISTS exported)
    panservo_install_library(${t})
  endforeach()
  set(cmakedir ${CMAKE_INSTALL_LIBDIR}/cmake/panservo)
  install(EXPORT panservoTargets NAMESPACE panservo:: DESTINATION ${cmakedir} COMPONENT dev)
  include(CMakePackageConfigHelpers)
  configure_package_config_file(${src}/cmake/panservoConfig.cmake.in
                                ${PROJECT_BINARY_DIR}/install/panservoConfig.cmake
                                INSTALL_DESTINATION ${cmakedir})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/install/panservoConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/install/panservoConfig.cmake
                ${PROJECT_BINARY_DIR}/install/panservoConfigVersion.cmake
          DESTINATION ${cmakedir} COMPONENT dev)
  panservo_pkg_config(panservo "panservo's controller core (Eigen only)" eigen3 panservo_core)
  if(TARGET panservo_robot)
    panservo_pkg_config(panservo-robot "panservo's robot side: core, wire codec and link" eigen3
                        panservo_robot)
  endif()
  # A core-only or robot-only build (a robot's computer) has no program to install.
  if(PANSERVO_CORE_ONLY OR PANSERVO_ROBOT_ONLY OR NOT TARGET panservo)
    return()
  endif()

  # The program, its modules and its data.
  install(TARGETS panservo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
  foreach(m panservo_video panservo_vision)
    if(TARGET ${m})
      install(TARGETS ${m} LIBRARY DESTINATION ${PANSERVO_INSTALL_MODULEDIR} COMPONENT runtime)
    endif()
  endforeach()
  install(DIRECTORY ${src}/assets/scenes ${src}/assets/sweeps ${src}/assets/baselines
          DESTINATION ${PANSERVO_INSTALL_DATADIR} COMPONENT runtime)
  if(PANSERVO_INSTALL_FONT)
    install(FILES ${src}/assets/fonts/DejaVuSans.ttf
            DESTINATION ${PANSERVO_INSTALL_DATADIR}/fonts COMPONENT font)
  endif()
  set(docdir ${CMAKE_INSTALL_DATADIR}/doc/panservo)
  # Debian's copyright format: panservo's stanza, then the font's own (assets/fonts).
  configure_file(${src}/cmake/copyright.in ${PROJECT_BINARY_DIR}/install/copyright @ONLY)
  file(READ ${src}/assets/fonts/LICENSE-DejaVu.txt font)
  string(REGEX REPLACE "^Files: \\*" "Files: assets/fonts/DejaVuSans.ttf" font "${font}")
  file(APPEND ${PROJECT_BINARY_DIR}/install/copyright "${font}")
  set_property(DIRECTORY ${src} APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
               ${src}/cmake/copyright.in ${src}/assets/fonts/LICENSE-DejaVu.txt)
  install(FILES ${PROJECT_BINARY_DIR}/install/copyright ${src}/README.md DESTINATION ${docdir}
          COMPONENT runtime)
  install(DIRECTORY ${src}/docs/ DESTINATION ${docdir}/docs COMPONENT runtime
          FILES_MATCHING PATTERN "*.md")

  # The man page (help2man, from --help) and bash completion, both made from the built
  # program's own help, so that they name every subcommand and option it has.
  if(NOT CMAKE_CROSSCOMPILING)
    find_program(PANSERVO_HELP2MAN help2man DOC "help2man, for the man page (Debian: help2man)")
    set(out ${PROJECT_BINARY_DIR}/install)
    set(outputs ${out}/panservo.bash)
    if(PANSERVO_HELP2MAN)
      list(APPEND outputs ${out}/panservo.1)
      install(FILES ${out}/panservo.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT runtime)
    else()
      message(STATUS "help2man not found: no man page (Debian: help2man)")
    endif()
    add_custom_command(OUTPUT ${outputs}
                       COMMAND ${CMAKE_COMMAND} -DPANSERVO=$<TARGET_FILE:panservo> -DOUT=${out}
                               -DHELP2MAN=${PANSERVO_HELP2MAN} -P ${src}/cmake/HelpFiles.cmake
                       DEPENDS panservo ${src}/cmake/HelpFiles.cmake
                       COMMENT "Man page and bash completion from panservo --help")
    add_custom_target(panservo_help_files ALL DEPENDS ${outputs})
    install(FILES ${out}/panservo.bash DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
            RENAME panservo COMPONENT runtime)
  endif()

  # The Debian packages: panservo (program, modules, data), python3-panservo, panservo-dev.
  set(CPACK_PACKAGE_NAME panservo)
  set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
  set(CPACK_PACKAGE_CONTACT "${PANSERVO_MAINTAINER}")
  set(CPACK_GENERATOR DEB)
  set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
  set(CPACK_DEB_COMPONENT_INSTALL ON)
  set(CPACK_COMPONENTS_ALL runtime dev)
  set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
  set(CPACK_DEBIAN_PACKAGE_SECTION science)
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME panservo)
  # Besides the libraries dpkg-shlibdeps finds: the font, and Mesa's EGL and llvmpipe, which
  # libglvnd loads at run time for the headless renderer.
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "fonts-dejavu-core, libegl-mesa0, libgl1-mesa-dri")
  # A description's first line is the package's summary.
  set(CPACK_DEBIAN_RUNTIME_DESCRIPTION
      "visual servo controller of a legged robot with a panning camera\n\
The panservo program: GUI, headless renderer, simulation, sweeps, basin maps,\n\
certification, regression checks, the camera in the loop and the serial robot link.")
  set(CPACK_DEBIAN_DEV_PACKAGE_NAME panservo-dev)
  set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "libeigen3-dev")
  set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
  set(CPACK_DEBIAN_DEV_DESCRIPTION
      "panservo's controller core and robot link for a robot's own build\n\
Static libraries, headers, a CMake package (find_package(panservo)) and\n\
pkg-config files.")
  if(TARGET panservo_python)
    list(APPEND CPACK_COMPONENTS_ALL python)
    set(CPACK_DEBIAN_PYTHON_PACKAGE_NAME python3-panservo)
    # panservo's: the camera module and the scenes.
    set(CPACK_DEBIAN_PYTHON_PACKAGE_DEPENDS "panservo (= ${PROJECT_VERSION}), python3, python3-numpy")
    set(CPACK_DEBIAN_PYTHON_PACKAGE_SECTION python)
    set(CPACK_DEBIAN_PYTHON_DESCRIPTION
        "panservo's simulation, sweeps and sensor map from Python\n\
import panservo: the same core as the panservo program, with traces as\n\
NumPy arrays.")
  endif()
  include(CPack)
endfunction()

cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL panservo_install_rules)
