// The termios serial port: raw 8N1 at a standard baud rate, non-blocking, opened
// exclusively (TIOCEXCL) unless it is a pseudo-terminal, input flushed on open so that a
// reconnect does not replay stale bytes. POSIX termios(3), Linux tty_ioctl(4).
#pragma once

#include "drivers/serial/serial_port.h"

namespace physiod::drivers::serial {

PortOpened open_termios_port(const PortOptions& options);

// Whether `baud` is a rate termios can set (B1200 .. B4000000).
bool is_standard_baud(int baud);

}  // namespace physiod::drivers::serial
