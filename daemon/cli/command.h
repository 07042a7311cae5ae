// physio subcommands. A subcommand is one file in daemon/cli/ that defines its
// function and registers it with a file-scope `const Registration`:
//
//   namespace { int run(const Args& a, Io& io) { ... } }
//   static const physiod::cli::Registration kReg{{"name", "one-line summary", "usage", run}};
//
// CMake compiles every daemon/cli/*.cpp into the physio executable, so adding a
// subcommand is adding that one file.
#pragma once

#include <iosfwd>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace physiod::cli {

using Args = std::vector<std::string>;  // arguments after the subcommand name

struct Io {
  std::istream& in;
  std::ostream& out;
  std::ostream& err;
};

// Exit codes shared by all subcommands.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

struct Command {
  std::string_view name;
  std::string_view summary;
  std::string_view usage;  // lines after "physio NAME"
  int (*run)(const Args& args, Io& io);
};

// A command's failure on its input (exit 1): "NAME: MESSAGE" as one line on stderr, any
// line breaks in MESSAGE (a parser's multi-line text) turned into spaces. NAME is the
// command as users type it ("physio fit"). Returns kExitFailure.
int report_failure(Io& io, std::string_view name, std::string_view message);

// The registered commands, sorted by name.
std::span<const Command> commands();
const Command* find_command(std::string_view name);

struct Registration {
  explicit Registration(Command c);
};

}  // namespace physiod::cli
