# CPACK_PRE_BUILD_SCRIPTS of the Debian package. The files are staged under the packaging prefix
# /usr, so CMAKE_INSTALL_SYSCONFDIR (etc, relative) lands in usr/etc; a Debian package keeps its
# settings in /etc, as GNUInstallDirs does for the prefix /usr. Moves usr/etc to etc.
if(NOT CPACK_PACKAGING_INSTALL_PREFIX STREQUAL "/usr")
  return()
endif()
set(staging "${CPACK_TEMPORARY_INSTALL_DIRECTORY}")
if(EXISTS "${staging}/usr/etc")
  if(EXISTS "${staging}/etc")
    message(FATAL_ERROR "move_sysconfdir.cmake: both usr/etc and etc are staged in ${staging}")
  endif()
  file(RENAME "${staging}/usr/etc" "${staging}/etc")
endif()
