// The subcommand table, filled by the Registration objects of each command file.
#include "daemon/cli/command.h"

#include <algorithm>
#include <ostream>

#include "model/text/utf8.h"

namespace physiod::cli {
namespace {

// Function-local so that registration from other translation units is safe at any
// static-initialisation order.
std::vector<Command>& table() {
  static std::vector<Command> t;
  return t;
}

}  // namespace

Registration::Registration(Command c) {
  auto& t = table();
  t.insert(std::upper_bound(t.begin(), t.end(), c, [](const Command& a, const Command& b) { return a.name < b.name; }),
           c);
}

std::span<const Command> commands() { return table(); }

int report_failure(Io& io, std::string_view name, std::string_view message) {
  std::string line(message);
  for (char& c : line)
    if (c == '\n' || c == '\r') c = ' ';
  // The rest of what is not one line of UTF-8 (bytes quoted from a file) as \xNN.
  io.err << name << ": " << text::escape_for_line(line) << '\n';
  return kExitFailure;
}

const Command* find_command(std::string_view name) {
  for (const Command& c : table())
    if (c.name == name) return &c;
  return nullptr;
}

}  // namespace physiod::cli
