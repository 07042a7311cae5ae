// The exercise-phase vocabulary (see exercise_phase.h).
#include "model/common/exercise_phase.h"

namespace physiod {

std::string_view to_string(ExercisePhase p) {
  switch (p) {
    case ExercisePhase::rest: return "rest";
    case ExercisePhase::descending: return "descending";
    case ExercisePhase::ascending: return "ascending";
    case ExercisePhase::level: return "level";
  }
  return "unknown";
}

std::optional<ExercisePhase> parse_exercise_phase(std::string_view name) {
  for (ExercisePhase p : kExercisePhases)
    if (to_string(p) == name) return p;
  return std::nullopt;
}

std::optional<ExercisePhase> exercise_phase_from_code(int code) {
  for (ExercisePhase p : kExercisePhases)
    if (code_of(p) == code) return p;
  return std::nullopt;
}

}  // namespace physiod
