// Names of the stride classes, and the phase a stride class means (phase_types.h).
#include "model/phase/phase_types.h"

namespace physiod::phase {

std::string_view to_string(StrideClass c) {
  switch (c) {
    case StrideClass::level: return "level";
    case StrideClass::ascent: return "ascent";
    case StrideClass::descent: return "descent";
  }
  return "?";
}

ExercisePhase phase_of(StrideClass c) {
  switch (c) {
    case StrideClass::ascent: return ExercisePhase::ascending;
    case StrideClass::descent: return ExercisePhase::descending;
    case StrideClass::level: return ExercisePhase::level;
  }
  return ExercisePhase::level;
}

}  // namespace physiod::phase
