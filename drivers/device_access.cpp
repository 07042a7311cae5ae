// What stands between the daemon's user and a device node (see device_access.h).
#include "drivers/device_access.h"

#include <grp.h>
#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

namespace physiod::drivers {
namespace {

// The mode as ls -l prints it: type, then rwx for owner, group, others.
std::string mode_text(mode_t m) {
  std::string s = S_ISCHR(m) ? "c" : S_ISBLK(m) ? "b" : S_ISDIR(m) ? "d" : S_ISREG(m) ? "-" : "?";
  const char* rwx = "rwxrwxrwx";
  for (int i = 0; i < 9; ++i) s += (m & (0400 >> i)) ? rwx[i] : '-';
  return s;
}

std::string group_name(gid_t g) {
  if (const group* gr = ::getgrgid(g)) return gr->gr_name;
  return std::to_string(g);
}

std::string user_name(uid_t u) {
  if (const passwd* pw = ::getpwuid(u)) return pw->pw_name;
  return std::to_string(u);
}

}  // namespace

std::string node_description(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return "";
  return path + " is " + user_name(st.st_uid) + ":" + group_name(st.st_gid) + " " + mode_text(st.st_mode);
}

std::string effective_user_name() { return user_name(::geteuid()); }

std::string access_hint(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return "";
  const std::string node = node_description(path);
  if ((st.st_mode & S_IRGRP) && (st.st_mode & S_IWGRP))
    return " (" + node + ": the user physiod runs as must be in group " + group_name(st.st_gid) + ")";
  return " (" + node + ": its group has no read and write access; a udev rule must give it, as "
                       "systemd/60-physiod.rules does)";
}

}  // namespace physiod::drivers
