// Who hears the coach's cues (model/protocol/controller.h): the session pipeline calls
// cue() with every cue the protocol controller issues. In physiod --simulate the simulated
// athlete (simulated_athlete.h) listens and obeys; with hardware a real athlete does, and
// nothing listens.
#pragma once

#include "model/protocol/controller.h"

namespace physiod::daemon {

class CueListener {
 public:
  virtual ~CueListener() = default;
  // Called from any thread; must return at once (no blocking work).
  virtual void cue(protocol::Cue c) = 0;
};

}  // namespace physiod::daemon
