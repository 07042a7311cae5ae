// The subcommand table, filled by the Registration objects of each command file.
#include "daemon/cli/command.h"

#include <algorithm>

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

const Command* find_command(std::string_view name) {
  for (const Command& c : table())
    if (c.name == name) return &c;
  return nullptr;
}

}  // namespace physiod::cli
