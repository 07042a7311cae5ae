// physio's option syntax (see options.h).
#include "daemon/cli/options.h"

#include <optional>
#include <ostream>

#include "daemon/cli/numbers.h"

namespace physiod::cli {

namespace {

const OptionSpec* find_spec(std::span<const OptionSpec> specs, std::string_view name) {
  for (const OptionSpec& s : specs)
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace

ParsedArgs parse_options(const Args& args, std::span<const OptionSpec> specs, std::size_t max_positional) {
  ParsedArgs parsed;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& word = args[i];
    if (word == "-" || !word.starts_with("-")) {
      if (parsed.positional.size() >= max_positional) throw UsageError{"unexpected argument '" + word + "'"};
      parsed.positional.push_back(word);
      continue;
    }
    std::string_view name = word;
    std::optional<std::string> inline_value;
    if (const auto eq = word.find('='); word.starts_with("--") && eq != std::string::npos) {
      name = std::string_view(word).substr(0, eq);
      inline_value = word.substr(eq + 1);
    }
    const OptionSpec* spec = find_spec(specs, name);
    if (!spec) throw UsageError{"unknown option '" + std::string(name) + "'"};
    if (!spec->takes_value) {
      if (inline_value) throw UsageError{"option " + std::string(name) + " takes no value"};
      parsed.options.push_back({spec->name, {}});
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= args.size()) throw UsageError{"option " + std::string(name) + " needs a value"};
      inline_value = args[++i];
    }
    parsed.options.push_back({spec->name, std::move(*inline_value)});
  }
  return parsed;
}

void bad_value(const ParsedOption& option, std::string_view want) {
  throw UsageError{"bad value '" + option.value + "' for " + std::string(option.name) + " (want " + std::string(want) +
                   ")"};
}

double number_value(const ParsedOption& option, std::string_view want) {
  const auto v = to_double(option.value);
  if (!v) bad_value(option, want);
  return *v;
}

int integer_value(const ParsedOption& option, std::string_view want) {
  const auto v = to_int(option.value);
  if (!v) bad_value(option, want);
  return *v;
}

int usage_failure(Io& io, std::string_view command, std::string_view message) {
  io.err << "physio " << command << ": " << message << " (usage: physio help " << command << ")\n";
  return kExitUsage;
}

}  // namespace physiod::cli
