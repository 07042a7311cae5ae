// The manual pages of the package (packaging/man/) against the programs' own help: every
// configuration key of `physiod --help`, with its default, is in physiod(8), and every
// command of `physio help`, with its summary, is a subsection of physio(1). A key or a
// command added to the code and not to the page (or the reverse) fails here.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <string>

#include "tests/support/process.h"

namespace physiod::test {
namespace {

// The text of a roff source with the escapes the pages use undone (\- hyphen, \(dq quote).
std::string roff_text(const std::string& path) {
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text = std::regex_replace(text, std::regex(R"(\\-)"), "-");
  return std::regex_replace(text, std::regex(R"(\\\(dq)"), "\"");
}

const std::string kManDir = std::string(PHYSIOD_SOURCE_DIR) + "/packaging/man/";

TEST(PackagingManPages, PhysiodListsEveryKeyOfHelp) {
  const RunResult help = run({PHYSIOD_BIN, "--help"});
  ASSERT_EQ(help.exit_code, 0);
  const std::string page = roff_text(kManDir + "physiod.8");
  ASSERT_FALSE(page.empty()) << kManDir << "physiod.8";
  // `--help`: "  key = default" lines; the page: ".B key = default" lines.
  const std::regex help_key(R"(\n  ([a-z_]+(\.[a-z_]+)*) = ([^\n]*))");
  std::set<std::string> in_help;
  for (std::sregex_iterator it(help.out.begin(), help.out.end(), help_key), end; it != end; ++it) {
    const std::string entry = (*it)[1].str() + " = " + (*it)[3].str();
    in_help.insert((*it)[1].str());
    EXPECT_NE(page.find("\n.B " + entry + "\n"), std::string::npos) << "physiod(8) lacks '" << entry << "'";
  }
  EXPECT_GE(in_help.size(), 15u) << help.out;
  const std::regex page_key(R"(\n\.B ([a-z_]+(\.[a-z_]+)*) = )");
  for (std::sregex_iterator it(page.begin(), page.end(), page_key), end; it != end; ++it)
    EXPECT_TRUE(in_help.count((*it)[1].str())) << "physiod(8) has a key physiod --help lacks: " << (*it)[1];
}

TEST(PackagingManPages, PhysioListsEveryCommand) {
  const RunResult help = run({PHYSIO_BIN, "help"});
  ASSERT_EQ(help.exit_code, 0);
  const std::string page = roff_text(kManDir + "physio.1");
  ASSERT_FALSE(page.empty()) << kManDir << "physio.1";
  const std::regex command(R"(\n  ([a-z][a-z-]*) +([^\n]+))");
  std::set<std::string> in_help;
  for (std::sregex_iterator it(help.out.begin(), help.out.end(), command), end; it != end; ++it) {
    in_help.insert((*it)[1].str());
    EXPECT_NE(page.find("\n.SS " + (*it)[1].str() + "\n" + (*it)[2].str() + ".\n"), std::string::npos)
        << "physio(1) lacks the command '" << (*it)[1] << "' with its summary '" << (*it)[2] << "'";
  }
  EXPECT_GE(in_help.size(), 10u) << help.out;
  const std::regex section(R"(\n\.SS ([a-z][a-z-]*)\n)");
  for (std::sregex_iterator it(page.begin(), page.end(), section), end; it != end; ++it)
    EXPECT_TRUE(in_help.count((*it)[1].str())) << "physio(1) has a command physio help lacks: " << (*it)[1];
}

}  // namespace
}  // namespace physiod::test
