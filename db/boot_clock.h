// Where in time a commit happened, as a later process of the same boot can read it: the
// kernel's boot id (a new random UUID at every boot, proc(5): /proc/sys/kernel/random/boot_id)
// and CLOCK_MONOTONIC, which runs from the boot and never jumps with the wall clock. Two
// instants with the same boot id are a duration apart; across a boot nothing is known
// (a gateway without an RTC may not even have the wall clock right after it).
#pragma once

#include <cstdint>
#include <string>

namespace physiod::db {

// This boot's id; empty when the kernel does not say (then no two instants compare).
std::string boot_id();
// CLOCK_MONOTONIC now, ns.
std::int64_t boot_monotonic_ns();

}  // namespace physiod::db
