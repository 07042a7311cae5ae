// physio: the command-line companion of physiod (offline tools and a client of the daemon).
#include <iostream>

#include "daemon/cli/command.h"
#include "model/text/utf8.h"
#include "physiod_version.h"

namespace {

using physiod::cli::commands;

void print_help(std::ostream& out) {
  out << "usage: physio COMMAND [ARGS]\n       physio help [COMMAND]\n       physio --version\n\ncommands:\n";
  for (const auto& c : commands()) out << "  " << c.name << std::string(c.name.size() < 14 ? 14 - c.name.size() : 1, ' ') << c.summary << '\n';
}

}  // namespace

int main(int argc, char** argv) {
  using namespace physiod::cli;
  const Args all(argv + 1, argv + argc);
  if (all.empty()) {
    print_help(std::cerr);
    return kExitUsage;
  }
  const std::string& name = all.front();
  if (name == "--version" || name == "version") {
    std::cout << "physio (" << physiod::kSoftware << ")\n";
    return kExitOk;
  }
  const auto is_help = [](const std::string& a) { return a == "help" || a == "--help" || a == "-h"; };
  // `physio help COMMAND` and `physio COMMAND --help` (or -h) say the same.
  if (is_help(name) || (all.size() == 2 && all[1] != "help" && is_help(all[1]))) {
    const bool asked_first = is_help(name);
    if (!asked_first || all.size() > 1) {
      const std::string& wanted = asked_first ? all[1] : name;
      const Command* c = find_command(wanted);
      if (!c) {
        std::cerr << "physio: no command " << physiod::text::quoted(wanted) << " (physio help lists them)\n";
        return kExitUsage;
      }
      std::cout << "physio " << c->name << ": " << c->summary << "\nusage: physio " << c->name << ' ' << c->usage
                << '\n';
      return kExitOk;
    }
    print_help(std::cout);
    return kExitOk;
  }
  const Command* c = find_command(name);
  if (!c) {
    std::cerr << "physio: unknown command " << physiod::text::quoted(name) << " (physio help lists them)\n";
    return kExitUsage;
  }
  Io io{std::cin, std::cout, std::cerr};
  try {
    return c->run(Args(all.begin() + 1, all.end()), io);
  } catch (const std::exception& e) {
    std::cerr << "physio " << name << ": " << physiod::text::escape_for_line(e.what()) << '\n';
    return kExitFailure;
  }
}
