# How systemd runs horizond: the unit, the user and groups it runs as, its
# configuration directory and the udev rules that give those groups the rig's
# devices (docs/systemd.md). Installed as the component "horizon-systemd".
include(GNUInstallDirs)

option(HORIZON_INSTALL_SYSTEMD "install the systemd unit, sysusers.d, tmpfiles.d and udev files" ON)

# Each directory is a cache variable; left empty, it is worked out here. Under the
# /usr prefix the distribution says where its files go (the pkg-config variables
# of systemd.pc and udev.pc: /lib/systemd/system on bookworm); under any other
# prefix the same layout is used below the prefix (systemd and udev also read
# /usr/local/lib/...), so `cmake --install --prefix DIR` never writes outside DIR.
#   horizon_install_dir(VAR DOC FALLBACK_BELOW_PREFIX PC_MODULE PC_VARIABLE [PC_SUFFIX])
function(horizon_install_dir var doc fallback module pc_variable)
  set(pc_suffix "${ARGN}")
  set(${var} "" CACHE PATH "${doc} (empty: worked out from the prefix)")
  set(dir "${${var}}")
  if(NOT dir AND CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    pkg_get_variable(from_pkg_config ${module} ${pc_variable})
    if(from_pkg_config)
      set(dir "${from_pkg_config}${pc_suffix}")
    endif()
  endif()
  if(NOT dir)
    set(dir "${fallback}")
  endif()
  set(${var}_RESOLVED "${dir}" PARENT_SCOPE)
endfunction()

horizon_install_dir(HORIZON_SYSTEMD_UNIT_DIR "where horizond.service is installed"
                    lib/systemd/system systemd systemdsystemunitdir)
horizon_install_dir(HORIZON_SYSUSERS_DIR "where the sysusers.d file is installed"
                    lib/sysusers.d systemd sysusersdir)
horizon_install_dir(HORIZON_TMPFILES_DIR "where the tmpfiles.d file is installed"
                    lib/tmpfiles.d systemd tmpfilesdir)
# udev.pc names udev's own directory; the rules live in its rules.d.
horizon_install_dir(HORIZON_UDEV_RULES_DIR "where the udev rules are installed"
                    lib/udev/rules.d udev udevdir /rules.d)

# The names horizond.service.in uses.
set(bindir "${CMAKE_INSTALL_FULL_BINDIR}")
set(docdir "${CMAKE_INSTALL_FULL_DOCDIR}")
configure_file(horizond.service.in ${CMAKE_CURRENT_BINARY_DIR}/horizond.service @ONLY)

if(HORIZON_INSTALL_SYSTEMD)
  set(component COMPONENT horizon-systemd)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/horizond.service
          DESTINATION ${HORIZON_SYSTEMD_UNIT_DIR_RESOLVED} ${component})
  install(FILES sysusers.d/horizond.conf DESTINATION ${HORIZON_SYSUSERS_DIR_RESOLVED} ${component})
  install(FILES tmpfiles.d/horizond.conf DESTINATION ${HORIZON_TMPFILES_DIR_RESOLVED} ${component})
  install(FILES udev/60-horizond.rules DESTINATION ${HORIZON_UDEV_RULES_DIR_RESOLVED} ${component})
  # Examples only: /etc/horizond/rig.json is the site's own file, copied from
  # one of these by hand (docs/systemd.md), and never overwritten by an install.
  file(GLOB example_configs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/rig.*.json)
  install(FILES ${example_configs} DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples ${component})
  install(FILES ${PROJECT_SOURCE_DIR}/docs/systemd.md DESTINATION ${CMAKE_INSTALL_DOCDIR} ${component})
endif()

message(STATUS "systemd unit: ${HORIZON_SYSTEMD_UNIT_DIR_RESOLVED}; udev rules: ${HORIZON_UDEV_RULES_DIR_RESOLVED}")
