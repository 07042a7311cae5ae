// physio's option syntax, in one place for every subcommand: "--name VALUE",
// "--name=VALUE" (long options), "-o VALUE" (short ones), flags without a value, and
// positional words (anything not starting with '-', and "-" for stdin). A command lists
// its options as a table, walks what parse_options() returns in command-line order, and
// throws UsageError for a value it refuses; usage_failure() writes the one-line message
// and gives the exit code 2 that every subcommand gives for bad usage.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/cli/command.h"

namespace physiod::cli {

struct UsageError {
  std::string message;
};

struct OptionSpec {
  std::string_view name;    // "--csv", "-o"
  bool takes_value = true;  // false: a flag ("--compare")
};

struct ParsedOption {
  std::string_view name;  // the spec's name, so commands compare against their own table
  std::string value;      // empty for a flag
};

struct ParsedArgs {
  std::vector<ParsedOption> options;    // in command-line order
  std::vector<std::string> positional;  // in order
};

// Splits `args` by `specs`. Throws UsageError: "unknown option 'X'", "option X needs a
// value", "option X takes no value", and "unexpected argument 'X'" for a positional word
// beyond the first `max_positional`.
ParsedArgs parse_options(const Args& args, std::span<const OptionSpec> specs, std::size_t max_positional = 0);

// The value as a number (the whole text, finite), an integer, or UsageError
// "bad value 'V' for NAME (want WANT)".
double number_value(const ParsedOption& option, std::string_view want);
int integer_value(const ParsedOption& option, std::string_view want);
[[noreturn]] void bad_value(const ParsedOption& option, std::string_view want);

// "physio COMMAND: MESSAGE (usage: physio help COMMAND)" on stderr; returns kExitUsage.
int usage_failure(Io& io, std::string_view command, std::string_view message);

}  // namespace physiod::cli
