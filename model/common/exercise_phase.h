// The exercise phase of a stair session: the one phase type of the whole tree (the phase
// detector's output, the protocol controller's and the virtual athlete's input, every
// frame, row and file). Codes and spellings are DESIGN.md's contract.
// Pure: the standard library only.
#pragma once

#include <optional>
#include <string_view>

namespace physiod {

// rest 0, descending 1, ascending 2 are also the identification input codes (seed chapter
// 5); level 3 is the detector's fourth class and is never used as a number in a model:
// identification_input() maps it.
enum class ExercisePhase { rest = 0, descending = 1, ascending = 2, level = 3 };

inline constexpr ExercisePhase kExercisePhases[] = {ExercisePhase::rest, ExercisePhase::descending,
                                                    ExercisePhase::ascending, ExercisePhase::level};

// "rest", "descending", "ascending", "level".
std::string_view to_string(ExercisePhase p);
// The inverse of to_string; nullopt for any other text.
std::optional<ExercisePhase> parse_exercise_phase(std::string_view name);
// The phase of a code 0..3; nullopt for any other.
std::optional<ExercisePhase> exercise_phase_from_code(int code);
inline constexpr int code_of(ExercisePhase p) { return static_cast<int>(p); }

// The identification input (METHOD.md "Identification input") for a phase, given the code
// fed last. Level walking on a stair session is the landing between two flights or the
// walk to the stairs; it keeps the code of the flight it follows (the athlete's effort on
// a landing is carried by the flight's metabolic demand, and a new number between 1 and 2
// would claim an intensity level the seed's model does not have). Level before any flight
// (previous = rest) stays rest's code 0.
inline constexpr int identification_input(ExercisePhase p, int previous_input) {
  return p == ExercisePhase::level ? previous_input : code_of(p);
}

}  // namespace physiod
