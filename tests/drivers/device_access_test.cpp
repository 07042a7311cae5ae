// The hint for a device node that cannot be opened: its owner, group and mode, and the
// group physiod's user must be in (or that the group has no access). Made on a file the
// test owns and gives to a group (the tests run as root; root itself is never refused, so
// the refusal cannot be reproduced here, only what is said about the node).
#include "drivers/device_access.h"

#include <grp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"

namespace physiod::drivers {
namespace {

TEST(DeviceAccess, NamesTheNodesGroupAndMode) {
  test::TempDir dir;
  const std::string node = (dir / "ttyUSB0").string();
  std::ofstream(node) << "";
  const group* g = ::getgrnam("dialout");
  if (!g) g = ::getgrnam("nogroup");
  ASSERT_NE(g, nullptr);
  const std::string name = g->gr_name;
  ASSERT_EQ(::chown(node.c_str(), 0, g->gr_gid), 0);
  ASSERT_EQ(::chmod(node.c_str(), 0660), 0);
  EXPECT_EQ(access_hint(node), " (" + node + " is root:" + name + " -rw-rw----: the user physiod runs as must be in group " +
                                   name + ")");
  ASSERT_EQ(::chmod(node.c_str(), 0600), 0);
  EXPECT_NE(access_hint(node).find("-rw-------: its group has no read and write access"), std::string::npos)
      << access_hint(node);
  EXPECT_EQ(access_hint((dir / "none").string()), "");
}

}  // namespace
}  // namespace physiod::drivers
