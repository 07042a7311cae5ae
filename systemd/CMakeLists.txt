# systemd/: unit, sysusers, tmpfiles, udev rules and the configuration.
# Where Debian 12 puts them (its own packages' paths, which its systemd and udev read; the
# unit and the rules under /lib, as bookworm's debhelper installs them).
install(FILES physiod.service physiod.socket DESTINATION /lib/systemd/system)
install(FILES physiod.sysusers DESTINATION /usr/lib/sysusers.d RENAME physiod.conf)
install(FILES physiod.tmpfiles DESTINATION /usr/lib/tmpfiles.d RENAME physiod.conf)
install(FILES 60-physiod.rules DESTINATION /lib/udev/rules.d)
# The configuration the unit names (a conffile of the package: packaging/debian/conffiles).
install(FILES physiod.json DESTINATION /etc/physiod)
# The dashboard announced over mDNS (avahi-daemon reads every file of this folder).
install(FILES physiod.avahi.xml DESTINATION /etc/avahi/services RENAME physiod.service)
