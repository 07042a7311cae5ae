// The API token's file (daemon/token_file.h) and its resolution with the configuration
// (daemon/api_token.h), on real files: made 0600 with 64 hex digits, read back the same,
// refused with the fix when others may read it, the configuration's key first.
#include "daemon/token_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "daemon/api_token.h"
#include "daemon/random_token.h"
#include "daemon/state_paths.h"
#include "tests/support/temp_dir.h"

namespace physiod::daemon {
namespace {

namespace fs = std::filesystem;

mode_t mode_of(const fs::path& p) {
  struct stat st {};
  EXPECT_EQ(::stat(p.c_str(), &st), 0) << p;
  return st.st_mode & 07777;
}

void write_token(const fs::path& p, const std::string& text, fs::perms perms) {
  std::ofstream(p) << text;
  fs::permissions(p, perms);
}

TEST(RandomToken, SixtyFourHexDigitsEachTimeNew) {
  const RandomToken a = random_token(), b = random_token();
  ASSERT_TRUE(a.token && b.token) << a.error;
  EXPECT_TRUE(std::regex_match(*a.token, std::regex("[0-9a-f]{64}"))) << *a.token;
  EXPECT_NE(*a.token, *b.token);
}

TEST(TokenFile, MadeMode0600AndReadBackTheSame) {
  test::TempDir dir;
  const fs::path file = dir / "token";
  ::umask(0);  // the most permissive umask: the file must still be 0600
  const TokenFile made = create_token_file(file);
  ::umask(022);
  ASSERT_EQ(made.status, TokenFileStatus::ok) << made.message;
  EXPECT_EQ(mode_of(file), 0600u);
  const TokenFile read = read_token_file(file);
  ASSERT_EQ(read.status, TokenFileStatus::ok) << read.message;
  EXPECT_EQ(read.token, made.token);
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1u) << "no temporary file left";
}

TEST(TokenFile, OthersMayReadItIsRefusedWithTheFix) {
  test::TempDir dir;
  const fs::path file = dir / "token";
  for (const fs::perms extra : {fs::perms::group_read, fs::perms::others_read, fs::perms::others_write}) {
    write_token(file, "0123456789abcdef0123456789abcdef\n", fs::perms::owner_read | fs::perms::owner_write | extra);
    const TokenFile r = read_token_file(file);
    EXPECT_EQ(r.status, TokenFileStatus::refused);
    EXPECT_NE(r.message.find("run 'chmod 600 " + file.string() + "'"), std::string::npos) << r.message;
    EXPECT_EQ(r.message.find("0123456789abcdef"), std::string::npos) << "never the token";
  }
  write_token(file, "0123456789abcdef0123456789abcdef\n",
              fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read);
  EXPECT_NE(read_token_file(file).message.find("has mode 0644"), std::string::npos);
}

TEST(TokenFile, ContentMissingAndFolders) {
  test::TempDir dir;
  const fs::path file = dir / "token";
  EXPECT_EQ(read_token_file(file).status, TokenFileStatus::missing);
  write_token(file, "0123456789abcdefXYZ_~.-\r\nsecond line ignored", fs::perms::owner_read);
  EXPECT_EQ(read_token_file(file).token, "0123456789abcdefXYZ_~.-") << "the first line, CR LF or not";
  write_token(file, "too short\n", fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(read_token_file(file).status, TokenFileStatus::refused);
  write_token(file, "", fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(read_token_file(file).status, TokenFileStatus::refused);
  fs::remove(file);
  fs::create_directory(file);
  EXPECT_EQ(read_token_file(file).status, TokenFileStatus::refused);
  EXPECT_EQ(create_token_file(dir / "no-such-folder" / "token").status, TokenFileStatus::refused);
}

TEST(ApiToken, TheConfigurationFirstThenTheFileMadeOnlyWhenAsked) {
  test::TempDir dir;
  const fs::path file = token_path_for_database(dir / "x.db");
  EXPECT_EQ(file, dir / "token") << "the token lives next to the database";
  Config c;
  ApiToken t = resolve_api_token(c, {file, false});
  EXPECT_FALSE(t.token);
  EXPECT_FALSE(fs::exists(file)) << "physio never makes the file";
  t = resolve_api_token(c, {file, true});
  ASSERT_TRUE(t.token) << t.message;
  EXPECT_EQ(t.origin, TokenOrigin::created_file);
  const std::string made = *t.token;
  t = resolve_api_token(c, {file, true});
  EXPECT_EQ(t.token, made);
  EXPECT_EQ(t.origin, TokenOrigin::file);
  c.api.token = "configured-token-0123456789";
  t = resolve_api_token(c, {file, true});
  EXPECT_EQ(t.token, c.api.token);
  EXPECT_EQ(t.origin, TokenOrigin::configuration);
}

}  // namespace
}  // namespace physiod::daemon
