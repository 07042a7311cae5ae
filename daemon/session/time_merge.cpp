// The pipeline's time merge (see time_merge.h).
#include "daemon/session/time_merge.h"

#include <utility>

namespace physiod::daemon::session {

void TimeMerge::add(SessionInput input) {
  if (auto* b = std::get_if<ImuBatch>(&input)) {
    for (drivers::imu::ImuSample& s : b->samples) {
      note(s.t_ns);
      imu_.push_back(std::move(s));
    }
  } else if (auto* br = std::get_if<BreathInput>(&input)) {
    note(br->breath.received_ns);
    breaths_.push_back(std::move(br->breath));
  } else if (auto* st = std::get_if<DeviceStatusInput>(&input)) {
    note(st->t_ns);
    statuses_.push_back(std::move(*st));
  } else {
    SessionControl& c = std::get<SessionControl>(input);
    note(c.t_ns);
    controls_.push_back(std::move(c));
  }
}

}  // namespace physiod::daemon::session
