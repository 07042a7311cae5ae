// The stored spellings of the row enums.
#include "db/rows.h"

namespace physiod::db {

const char* to_text(HrMaxSource v) { return v == HrMaxSource::measured ? "measured" : "age"; }

const char* to_text(SessionState v) {
  switch (v) {
    case SessionState::running:
      return "running";
    case SessionState::recovering:
      return "recovering";
    case SessionState::stopped:
      return "stopped";
    case SessionState::interrupted:
      return "interrupted";
  }
  return "interrupted";
}

const char* to_text(BreathVerdict v) {
  switch (v) {
    case BreathVerdict::kept:
      return "kept";
    case BreathVerdict::outlier:
      return "outlier";
    case BreathVerdict::invalid:
      return "invalid";
  }
  return "invalid";
}

const char* to_text(ModelOutput v) { return v == ModelOutput::vo2 ? "vo2" : "vco2"; }

}  // namespace physiod::db
