// Names of the stride classes and exercise phases (phase_types.h).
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

std::string_view to_string(ExercisePhase p) {
  switch (p) {
    case ExercisePhase::standing: return "standing";
    case ExercisePhase::descending: return "descending";
    case ExercisePhase::ascending: return "ascending";
    case ExercisePhase::level: return "level";
  }
  return "?";
}

std::optional<ExercisePhase> parse_exercise_phase(std::string_view name) {
  for (ExercisePhase p : {ExercisePhase::standing, ExercisePhase::descending, ExercisePhase::ascending,
                          ExercisePhase::level})
    if (to_string(p) == name) return p;
  return std::nullopt;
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
