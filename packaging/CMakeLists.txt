# packaging/: the Debian package of physiod, made by CPack's DEB generator from this build
# tree (`scripts/package`; `cpack -G DEB` in build/release or build/arm64).
#
# CPack rather than debhelper: the package is made from the same CMake tree that CI builds
# and tests, for amd64 and for the arm64 cross-build alike, with no second build system
# and no debian/rules to keep in step with CMakeLists.txt. What debhelper would add by
# itself is written out here: the maintainer scripts (debian/postinst, prerm, postrm), the
# conffiles list, the compressed manual pages and changelog, stripped binaries, and the
# shared-library dependencies (dpkg-shlibdeps).

# Manual pages and the changelog (changelog.gz: a native package, the project packages
# itself), compressed as Debian's policy asks (gzip -9n:
# best compression, no name or time stamp, so the package is reproducible).
set(gzipped)
foreach(source man/physiod.8 man/physio.1 debian/changelog)
  get_filename_component(name ${source} NAME)
  set(output ${CMAKE_CURRENT_BINARY_DIR}/${name}.gz)
  add_custom_command(OUTPUT ${output}
    COMMAND gzip -9nc ${CMAKE_CURRENT_SOURCE_DIR}/${source} > ${output}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${source} VERBATIM)
  list(APPEND gzipped ${output})
endforeach()
add_custom_target(physiod_package_docs ALL DEPENDS ${gzipped})

install(FILES ${CMAKE_CURRENT_BINARY_DIR}/physiod.8.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man8)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/physio.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
set(doc_dir ${CMAKE_INSTALL_DATADIR}/doc/physiod)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz debian/copyright DESTINATION ${doc_dir})
install(FILES ${PHYSIOD_ROOT}/README.md ${PHYSIOD_ROOT}/THIRD_PARTY_NOTICES.md DESTINATION ${doc_dir})
# The gateway's own TLS certificate, made by postinst (physiod(8), TLS).
install(PROGRAMS make-tls-certificate DESTINATION lib/physiod)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME physiod)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "physiod team <physiod@example.org>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # physiod_0.1.0_amd64.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "stair-session physiology daemon for a gateway board")
# The long description; CPack indents each line by one space and writes an empty line as
# " ." (Debian policy 5.6.13).
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "physiod reads an ankle IMU (ICM-20948 over I2C) and a portable gas analyser
(breath-by-breath VO2, VCO2 and heart rate over a serial port), detects the
exercise phase, cues the coach to keep the heart rate in its zone, identifies
live how VO2 and VCO2 respond to the phase, and stores every session in
SQLite. It serves a REST and WebSocket API and the coach's phone dashboard.

This package holds the daemon, the physio field tool, the hardened systemd
unit and the dashboard, served over HTTP and over HTTPS with a certificate
made for each gateway at installation.")
# Architecture: dpkg's name for the target (arm64 from the cross toolchain's processor).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE amd64)
endif()
# Library dependencies from the binaries (dpkg-shlibdeps), and what the maintainer scripts
# and the unit call: systemd-sysusers and systemd-tmpfiles (systemd), deb-systemd-helper
# and deb-systemd-invoke (init-system-helpers), openssl (make-tls-certificate).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd, init-system-helpers (>= 1.54), openssl")
# avahi-daemon announces the dashboard as http://HOSTNAME.local/ (systemd/physiod.avahi.xml).
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "avahi-daemon")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
  ${CMAKE_CURRENT_SOURCE_DIR}/debian/conffiles
  ${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst
  ${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm
  ${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
