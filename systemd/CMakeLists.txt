# systemd/: unit, sysusers, tmpfiles, udev rules and the example configuration.
install(FILES physiod.service DESTINATION lib/systemd/system)
install(FILES physiod.sysusers DESTINATION lib/sysusers.d RENAME physiod.conf)
install(FILES physiod.tmpfiles DESTINATION lib/tmpfiles.d RENAME physiod.conf)
install(FILES 60-physiod.rules DESTINATION lib/udev/rules.d)
install(FILES physiod.json DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)
