# Installation, the exported CMake package and the Debian package (CPack).
#
# `cmake --install <build> [--prefix P]` installs (GNUInstallDirs, paths relative to P):
#   component Runtime:      bin/gyrogate, bin/gyrocal, bin/gyrogate-view;
#                           etc/gyrogate/gyrogate.toml (CMAKE_INSTALL_SYSCONFDIR);
#                           share/gyrogate/gyrogate.dbc, gyrogate.eds; lib/systemd/system/gyrogate.service;
#                           share/doc/gyrogate/README.md (+ docs/ when it has files)
#   component Development:  the model's runtime library (gyrogate::model, no Ceres) for programs
#                           that apply a model file: include/gyrogate/{model,base}/*.hpp (not
#                           the implementation's own headers, GYROGATE_MODEL_INTERNAL_HEADERS),
#                           <libdir>/libgyrogate_model.a,
#                           <libdir>/cmake/gyrogate/ (find_package(gyrogate CONFIG))
# `cpack -G DEB` (./run package) makes gyrogate_<version>_<arch>.deb of the Runtime component
# only, installed under /usr with the settings file in /etc/gyrogate (a conffile); the
# maintainer scripts are in cmake/debian/.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# --- Programs and data ------------------------------------------------------------------------
foreach(program IN ITEMS gyrogate gyrocal gyrogate-view)
  if(TARGET ${program})
    install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT Runtime)
  endif()
endforeach()
install(FILES config/gyrogate.toml DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/gyrogate
        COMPONENT Runtime)
install(FILES config/gyrogate.dbc config/gyrogate.eds DESTINATION ${CMAKE_INSTALL_DATADIR}/gyrogate COMPONENT Runtime)
# systemd's system unit directory of Debian packages (not under CMAKE_INSTALL_LIBDIR, which is
# multiarch on Debian: systemd reads <prefix>/lib/systemd/system).
install(FILES config/gyrogate.service DESTINATION lib/systemd/system COMPONENT Runtime)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT Runtime)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT Runtime)

# --- The model library as a CMake package: find_package(gyrogate CONFIG) -> gyrogate::model ---
# The model's runtime only (model/*.hpp, not model/training/): what a program needs to apply a
# model file, without Ceres. Its headers keep their spelling: include dir
# <prefix>/include/gyrogate, #include "model/axis_compensator.hpp"; they include nothing of the project
# but base/ (docs/architecture.md), which is installed beside them as the header-only target
# gyrogate::base. The library is static and built as the project builds it (no -fPIC): Debian's
# GCC makes position-independent executables by default, so it links into programs; a consumer
# that is itself a shared library would need -DCMAKE_POSITION_INDEPENDENT_CODE=ON for this build.
set(GYROGATE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/gyrogate)
add_library(gyrogate::model ALIAS gyrogate_model)  # the same names inside this build
add_library(gyrogate::base ALIAS gyrogate_base)
set_target_properties(gyrogate_model PROPERTIES EXPORT_NAME model)
set_target_properties(gyrogate_base PROPERTIES EXPORT_NAME base)
# gyrogate_library() gives the source tree as include directory; in the export it is replaced by
# the installed include/gyrogate.
foreach(target gyrogate_model gyrogate_base)
  get_target_property(includes ${target} INTERFACE_INCLUDE_DIRECTORIES)
  set(build_includes)
  foreach(dir IN LISTS includes)
    list(APPEND build_includes "$<BUILD_INTERFACE:${dir}>")
  endforeach()
  set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${build_includes}")
endforeach()
install(TARGETS gyrogate_model gyrogate_base EXPORT gyrogateTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Development
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gyrogate)
# Every model/*.hpp but the implementation's own (GYROGATE_MODEL_INTERNAL_HEADERS, model/).
set(internal_patterns)
foreach(h IN LISTS GYROGATE_MODEL_INTERNAL_HEADERS)
  list(APPEND internal_patterns PATTERN "${h}" EXCLUDE)
endforeach()
install(DIRECTORY model/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gyrogate/model
        COMPONENT Development FILES_MATCHING PATTERN "*.hpp" PATTERN "training" EXCLUDE
        ${internal_patterns})
install(DIRECTORY base/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gyrogate/base
        COMPONENT Development FILES_MATCHING PATTERN "*.hpp")
install(EXPORT gyrogateTargets NAMESPACE gyrogate:: DESTINATION ${GYROGATE_CMAKE_DIR}
        COMPONENT Development)
configure_package_config_file(cmake/gyrogateConfig.cmake.in
                              "${PROJECT_BINARY_DIR}/gyrogateConfig.cmake"
                              INSTALL_DESTINATION ${GYROGATE_CMAKE_DIR})
# 0.x: a minor version may change the model library's API.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/gyrogateConfigVersion.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/gyrogateConfig.cmake"
              "${PROJECT_BINARY_DIR}/gyrogateConfigVersion.cmake"
        DESTINATION ${GYROGATE_CMAKE_DIR} COMPONENT Development)

# --- Debian package -----------------------------------------------------------------------------
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME gyrogate)
set(CPACK_PACKAGE_VENDOR "gyrogate team")
set(CPACK_PACKAGE_CONTACT "gyrogate team")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "gateway from a MEMS rate gyro (RS422) to SocketCAN and Modbus, with learned compensation")
string(CONCAT CPACK_PACKAGE_DESCRIPTION
       "gyrogate reads a rate gyro's frames from a serial tty, corrects the rates with a model "
       "trained by gyrocal and publishes them on CAN and Modbus (TCP and RTU). gyrogate-view "
       "shows what the gateway publishes.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)  # the build is RelWithDebInfo: the package gets no debug info
# One package of the daemon and its files: only the component Runtime of this build tree (the
# model library's development files stay with `cmake --install`).
set(CPACK_INSTALL_CMAKE_PROJECTS "${PROJECT_BINARY_DIR};${PROJECT_NAME};Runtime;/")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "gyrogate team")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # gyrogate_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)   # Depends from the ELF files (dpkg-shlibdeps, dpkg-dev)
set(CPACK_DEBIAN_PACKAGE_DEPENDS adduser)  # postinst/postrm; added to the computed list
# Under the prefix /usr, etc/ moves to /etc (as GNUInstallDirs does for the prefix /usr).
set(CPACK_PRE_BUILD_SCRIPTS "${PROJECT_SOURCE_DIR}/cmake/debian/move_sysconfdir.cmake")
file(WRITE "${PROJECT_BINARY_DIR}/debian/conffiles" "/etc/gyrogate/gyrogate.toml\n")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${PROJECT_BINARY_DIR}/debian/conffiles"
    "${PROJECT_SOURCE_DIR}/cmake/debian/postinst" "${PROJECT_SOURCE_DIR}/cmake/debian/prerm"
    "${PROJECT_SOURCE_DIR}/cmake/debian/postrm")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
