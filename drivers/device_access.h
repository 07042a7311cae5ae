// Why a device node could not be opened (EACCES, EPERM), said so that whoever deploys the
// gateway can act on it: the node's owner, group and mode as `ls -l` shows them, and the
// group the user physiod runs as must be in (the packaged udev rules give the I2C bus,
// the GPIO chips and the serial adapters to groups i2c, gpio and dialout, 0660:
// systemd/60-physiod.rules), or that the mode gives its group no access at all.
#pragma once

#include <string>

namespace physiod::drivers {

// " (/dev/ttyUSB0 is root:dialout crw-rw----: the user physiod runs as must be in group
// dialout)"; empty when the node cannot be read at all (then the error says enough).
std::string access_hint(const std::string& path);

// "PATH is OWNER:GROUP MODE" as `ls -l` shows them (any file: the state folder's messages
// use it too); empty when `path` cannot be read at all.
std::string node_description(const std::string& path);
// The name of the user this process runs as (its effective uid), else the number.
std::string effective_user_name();

}  // namespace physiod::drivers
