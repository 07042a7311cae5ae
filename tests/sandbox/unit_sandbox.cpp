// unit_sandbox: runs one command inside the sandbox that systemd/physiod.service would give
// it, on machines without systemd as PID 1 (the test tests/integration/unit_sandbox_test.cpp).
// Must run as root (it makes namespaces and mounts, then drops to the unit's user), on Linux
// 5.12 or later (mount_setattr(2)).
//
//   unit_sandbox --unit FILE [--strict] [--user NAME] [--read-write PATH]...
//                {[--] COMMAND [ARG...] | --call-denied swapoff|netlink}
//
// The settings are read from the unit's [Service] section, so that the run follows the unit
// when it changes. Reproduced (systemd.exec(5) names):
//   ProtectSystem=strict   every mount read-only except the API trees /dev and /proc
//                          (mount_setattr(2) per mount of /proc/self/mountinfo, other flags kept)
//   ProtectKernelTunables= /sys and /proc/sys read-only as well
//   ReadWritePaths=        each path bound onto itself read-write (plus --read-write PATH, as a
//                          drop-in adding ReadWritePaths= would); a path absent here is skipped
//                          and named (StateDirectory=, which makes /var/lib/physiod, is not run)
//   PrivateTmp=yes         a fresh tmpfs (mode 1777) on /tmp and /var/tmp
//   ProtectHome=yes        /home, /root, /run/user covered by an empty read-only tmpfs, mode 0
//   PrivateMounts=         a mount namespace (namespaces(7): CLONE_NEWNS) whose mounts are
//                          slaves of the host's: nothing done here propagates out
//   ProtectHostname=yes    a UTS namespace (CLONE_NEWUTS); PrivateIPC=yes would add CLONE_NEWIPC,
//                          this unit does not ask for it (RemoveIPC= only acts at stop)
//   User= Group= SupplementaryGroups=  the unit's user (or --user NAME: its primary group);
//                          groups absent on this machine are skipped and counted
//   CapabilityBoundingSet= (empty) every capability dropped from the bounding set
//                          (prctl(2) PR_CAPBSET_DROP), inheritable and ambient sets cleared
//   NoNewPrivileges=yes    prctl(2) PR_SET_NO_NEW_PRIVS
//   UMask=                 umask(2)
//   SystemCallFilter=      seccomp(2) allow-list of the names `systemd-analyze syscall-filter`
//                          prints for the groups (nested @groups expanded; @default added first
//                          as systemd does for an allow-list; ~entries subtracted); names
//                          libseccomp does not know as native syscalls here are skipped
//   SystemCallErrorNumber= the action for any other call: that errno; --strict: kill the
//                          process (SCMP_ACT_KILL_PROCESS), which shows that the command does
//                          not depend on a denied call merely failing
//   SystemCallArchitectures=native  libseccomp's filter holds the native ABI only: a call
//                          of another ABI (x32, i386) kills
//   RestrictAddressFamilies= socket(2) with another family fails with EAFNOSUPPORT (--strict: kills)
//   MemoryDenyWriteExecute=yes  mmap(2) with PROT_WRITE|PROT_EXEC, mprotect(2)/pkey_mprotect(2)
//                          with PROT_EXEC and shmat(2) with SHM_EXEC fail with EPERM (--strict: kill)
//   RestrictNamespaces=yes unshare(2)/clone(2) with a namespace flag and setns(2) fail with EPERM
//                          (--strict: kill); clone3(2) fails with ENOSYS as under systemd (its
//                          flags are in memory a filter cannot read; glibc then uses clone(2))
//   a clean environment (PATH, HOME, USER, LOGNAME, SHELL; the sanitizer runtimes' options,
//   leak checking off) and / as working directory.
// NOT reproduced: DevicePolicy=/DeviceAllow= (the cgroup device controller; a pty, major 136,
// would be denied by the unit, it stands in for a ttyUSB here), ProtectProc=/ProcSubset= (a new
// /proc mount with hidepid= in a PID namespace), ProtectKernelModules=/ProtectKernelLogs=/
// ProtectControlGroups= beyond the read-only /sys, ProtectClock= (its device rules),
// RestrictSUIDSGID=, RestrictRealtime= (its sched_setscheduler() argument filter; @resources
// is denied whole anyway), LockPersonality=, KeyringMode=, Type=notify/WatchdogSec= (no
// NOTIFY_SOCKET: physiod then does not notify), StateDirectory= (see ReadWritePaths= above).
//
// --call-denied CALL: instead of a command, make one denied call once the sandbox is set and
// print its result: swapoff (swapoff(2), in @swap, part of @privileged; harmless, on a path
// that does not exist) or netlink (socket(2) of AF_NETLINK, outside RestrictAddressFamilies=).
// Output: one "unit_sandbox:" summary line on stderr, then the command's own output.
// Exit: the command's (exec), 2 for a bad command line or unit, 1 when the sandbox failed.
#include <fcntl.h>
#include <grp.h>
#include <linux/capability.h>
#include <pwd.h>
#include <sched.h>
#include <seccomp.h>
#include <sys/mman.h>
#include <sys/mount.h>
#include <sys/prctl.h>
#include <sys/shm.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

[[noreturn]] void die(int code, const std::string& what) {
  std::fprintf(stderr, "unit_sandbox: %s\n", what.c_str());
  std::exit(code);
}
[[noreturn]] void die_errno(const std::string& what) { die(1, what + ": " + std::strerror(errno)); }

// The [Service] section's assignments, each key's values in order (an empty assignment
// resets the list, systemd.exec(5); space-separated values are split).
struct Unit {
  std::map<std::string, std::vector<std::string>> lists;
  std::map<std::string, std::string> last;  // single-valued keys: the last assignment wins
  const std::vector<std::string>& list(const std::string& k) const {
    static const std::vector<std::string> none;
    const auto it = lists.find(k);
    return it == lists.end() ? none : it->second;
  }
  std::string value(const std::string& k, const std::string& fallback = "") const {
    const auto it = last.find(k);
    return it == last.end() ? fallback : it->second;
  }
  bool yes(const std::string& k) const {
    const std::string v = value(k);
    return v == "yes" || v == "true" || v == "1" || v == "on";
  }
};

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> w;
  for (std::string x; in >> x;) w.push_back(x);
  return w;
}

Unit read_unit(const std::string& path) {
  std::ifstream in(path);
  if (!in) die(2, "cannot read the unit " + path);
  Unit u;
  std::string line, section;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#' || line[first] == ';') continue;
    if (line[first] == '[') {
      section = line.substr(first);
      continue;
    }
    const auto eq = line.find('=');
    if (section != "[Service]" || eq == std::string::npos) continue;
    const std::string key = line.substr(first, eq - first), value = line.substr(eq + 1);
    u.last[key] = value;
    std::vector<std::string>& l = u.lists[key];
    const std::vector<std::string> w = words(value);
    if (w.empty()) l.clear();
    // A "~" list is kept as one entry whose words all carry the "~" (SystemCallFilter=,
    // RestrictAddressFamilies=: systemd.exec(5) applies the tilde to the whole assignment).
    const bool deny = !w.empty() && w.front().starts_with('~');
    for (std::string x : w) {
      if (deny && !x.starts_with('~')) x = "~" + x;
      l.push_back(x);
    }
  }
  return u;
}

// `systemd-analyze syscall-filter`: every group it knows with its entries (names and nested
// @groups). Its listing: a group's name at the line start, its entries indented, a "#"
// comment under the name; at the end, "#" lines of the calls in no group.
using Groups = std::map<std::string, std::vector<std::string>>;

Groups read_groups() {
  FILE* p = ::popen("systemd-analyze syscall-filter 2>/dev/null", "r");
  if (!p) die_errno("popen systemd-analyze");
  Groups groups;
  std::string current;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) {
    const std::vector<std::string> w = words(buf);
    if (w.empty()) continue;
    const bool indented = buf[0] == ' ' || buf[0] == '\t';
    if (!indented) current = w.front().starts_with('@') ? w.front() : "";
    else if (!current.empty() && !w.front().starts_with('#')) groups[current].push_back(w.front());
  }
  if (::pclose(p) != 0 || groups.empty()) die(2, "systemd-analyze syscall-filter failed (package systemd)");
  return groups;
}

void expand(const std::string& entry, const Groups& groups, std::set<std::string>& into) {
  if (!entry.starts_with('@')) {
    into.insert(entry.substr(0, entry.find(':')));  // a "name:errno" suffix is not the name
    return;
  }
  const auto g = groups.find(entry);
  if (g == groups.end()) die(2, "SystemCallFilter=: systemd-analyze knows no group " + entry);
  for (const std::string& e : g->second) expand(e, groups, into);
}

// SystemCallFilter= as systemd merges it: an allow-list (its first assignment without "~"),
// @default added first, later "~" entries removed, later plain entries added.
std::set<std::string> allowed_names(const Unit& u) {
  const std::vector<std::string>& f = u.list("SystemCallFilter");
  if (f.empty()) die(2, "the unit sets no SystemCallFilter=: nothing to reproduce");
  if (f.front().starts_with('~')) die(2, "SystemCallFilter= starts as a deny list: only an allow-list is reproduced");
  const Groups groups = read_groups();
  std::set<std::string> allowed;
  expand("@default", groups, allowed);
  for (const std::string& e : f) {
    if (e.starts_with('~')) {
      std::set<std::string> deny;
      expand(e.substr(1), groups, deny);
      for (const std::string& n : deny) allowed.erase(n);
    } else {
      expand(e, groups, allowed);
    }
  }
  return allowed;
}

int errno_named(const std::string& name) {
  // Every errno is below 4096 (systemd.exec(5), SystemCallErrorNumber=: 0...4095).
  constexpr int kErrnoMax = 4096;
  for (int e = 1; e < kErrnoMax; ++e) {
    const char* n = ::strerrorname_np(e);
    if (n && name == n) return e;
  }
  die(2, "SystemCallErrorNumber=" + name + " is no errno name");
}

int family_named(const std::string& name) {
  static const std::map<std::string, int> families{
      {"AF_UNIX", AF_UNIX},         {"AF_LOCAL", AF_LOCAL},   {"AF_INET", AF_INET},       {"AF_INET6", AF_INET6},
      {"AF_NETLINK", AF_NETLINK},   {"AF_PACKET", AF_PACKET}, {"AF_BLUETOOTH", AF_BLUETOOTH},
      {"AF_CAN", AF_CAN},           {"AF_VSOCK", AF_VSOCK},   {"AF_ALG", AF_ALG},         {"AF_XDP", AF_XDP}};
  const auto it = families.find(name);
  if (it == families.end()) die(2, "RestrictAddressFamilies=: unknown family " + name);
  return it->second;
}

struct Options {
  std::string unit;
  bool strict = false;
  std::string call_denied;
  std::string user;
  std::vector<std::string> read_write;
  std::vector<std::string> command;
};

Options parse_args(int argc, char** argv) {
  Options o;
  int i = 1;
  auto value = [&](const std::string& flag) -> std::string {
    if (i + 1 >= argc) die(2, flag + " needs a value");
    return argv[++i];
  };
  for (; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--unit") o.unit = value(a);
    else if (a == "--strict") o.strict = true;
    else if (a == "--call-denied") o.call_denied = value(a);
    else if (a == "--user") o.user = value(a);
    else if (a == "--read-write") o.read_write.push_back(value(a));
    else if (a == "--") { ++i; break; }
    else if (a.starts_with("--")) die(2, "unknown option " + a);
    else break;
  }
  for (; i < argc; ++i) o.command.push_back(argv[i]);
  if (o.unit.empty()) die(2, "usage: unit_sandbox --unit FILE [--strict] [--user NAME] [--read-write PATH]... "
                             "{[--] COMMAND [ARG...] | --call-denied swapoff|netlink}");
  if (o.command.empty() == o.call_denied.empty()) die(2, "a command or --call-denied, not both");
  if (!o.call_denied.empty() && o.call_denied != "swapoff" && o.call_denied != "netlink")
    die(2, "--call-denied " + o.call_denied + ": swapoff or netlink");
  return o;
}

// ---- mounts -------------------------------------------------------------------------------

// /proc/self/mountinfo's mount points (field 5, octal escapes such as \040 decoded), in order.
std::vector<std::string> mount_points() {
  std::ifstream in("/proc/self/mountinfo");
  std::vector<std::string> points;
  for (std::string line; std::getline(in, line);) {
    const std::vector<std::string> f = words(line);
    if (f.size() < 5) continue;
    std::string p;
    for (std::size_t k = 0; k < f[4].size(); ++k) {
      if (f[4][k] == '\\' && k + 3 < f[4].size()) {
        p += static_cast<char>(std::stoi(f[4].substr(k + 1, 3), nullptr, 8));
        k += 3;
      } else {
        p += f[4][k];
      }
    }
    points.push_back(p);
  }
  return points;
}

bool under(const std::string& path, const std::string& top) {
  return path == top || path.starts_with(top + "/");
}

void set_read_only(const std::string& path, bool read_only) {
  mount_attr attr{};
  (read_only ? attr.attr_set : attr.attr_clr) = MOUNT_ATTR_RDONLY;
  if (::mount_setattr(AT_FDCWD, path.c_str(), 0, &attr, sizeof attr) != 0) die_errno("mount_setattr " + path);
}

void bind_self(const std::string& path) {
  if (::mount(path.c_str(), path.c_str(), nullptr, MS_BIND | MS_REC, nullptr) != 0) die_errno("bind " + path);
}

void tmpfs(const std::string& path, const char* mode, bool read_only) {
  const std::string data = std::string("mode=") + mode;
  const unsigned long flags = MS_NOSUID | MS_NODEV | (read_only ? MS_RDONLY : 0);
  if (::mount("tmpfs", path.c_str(), "tmpfs", flags, data.c_str()) != 0) die_errno("tmpfs on " + path);
}

// Returns the ReadWritePaths= skipped because they are absent here.
std::vector<std::string> set_up_mounts(const Unit& u, const Options& o) {
  // PrivateMounts=: slaves of the host's mounts, so nothing below propagates back.
  if (::mount(nullptr, "/", nullptr, MS_REC | MS_SLAVE, nullptr) != 0) die_errno("make / a slave");
  const std::string protect_system = u.value("ProtectSystem", "no");
  if (protect_system != "strict") die(2, "ProtectSystem=" + protect_system + ": only strict is reproduced");
  const bool tunables = u.yes("ProtectKernelTunables");
  for (const std::string& p : mount_points()) {
    // strict: all read-only but the API trees; ProtectKernelTunables= takes /sys as well.
    const bool api = under(p, "/dev") || under(p, "/proc") || (under(p, "/sys") && !tunables);
    if (!api) set_read_only(p, true);
  }
  if (tunables) {
    bind_self("/proc/sys");
    set_read_only("/proc/sys", true);
  }
  std::vector<std::string> paths = u.list("ReadWritePaths"), skipped;
  paths.insert(paths.end(), o.read_write.begin(), o.read_write.end());
  for (std::string p : paths) {
    const bool optional = p.starts_with('-');  // systemd.exec(5): "-" ignores a missing path
    if (optional) p.erase(0, 1);
    if (!std::filesystem::exists(p)) {
      skipped.push_back(p);
      continue;
    }
    bind_self(p);
    set_read_only(p, false);
  }
  if (u.yes("PrivateTmp"))
    for (const char* t : {"/tmp", "/var/tmp"}) tmpfs(t, "1777", false);
  const std::string home = u.value("ProtectHome", "no");
  if (home == "yes") {
    for (const char* h : {"/home", "/root", "/run/user"})
      if (std::filesystem::exists(h)) tmpfs(h, "0000", true);
  } else if (home != "no") {
    die(2, "ProtectHome=" + home + ": only yes is reproduced");
  }
  return skipped;
}

// ---- credentials --------------------------------------------------------------------------

struct Credentials {
  uid_t uid;
  gid_t gid;
  std::vector<gid_t> groups;
  std::vector<std::string> missing_groups;
  std::string name, home, shell;
};

Credentials credentials(const Unit& u, const Options& o) {
  const std::string user = o.user.empty() ? u.value("User") : o.user;
  if (user.empty()) die(2, "the unit has no User=");
  const passwd* pw = ::getpwnam(user.c_str());
  if (!pw) die(2, "no user '" + user + "' on this machine (--user NAME runs as another)");
  Credentials c{pw->pw_uid, pw->pw_gid, {}, {}, pw->pw_name, pw->pw_dir, pw->pw_shell};
  // The unit's Group= belongs to its own User=; with --user, that user's primary group.
  if (o.user.empty() && !u.value("Group").empty()) {
    const group* g = ::getgrnam(u.value("Group").c_str());
    if (!g) die(2, "no group '" + u.value("Group") + "' on this machine");
    c.gid = g->gr_gid;
  }
  for (const std::string& name : u.list("SupplementaryGroups")) {
    const group* g = ::getgrnam(name.c_str());
    if (g) c.groups.push_back(g->gr_gid);
    else c.missing_groups.push_back(name);
  }
  return c;
}

int last_capability() {
  std::ifstream in("/proc/sys/kernel/cap_last_cap");
  int last = -1;
  if (!(in >> last)) die(1, "cannot read /proc/sys/kernel/cap_last_cap");
  return last;
}

void drop_privileges(const Unit& u, const Credentials& c) {
  const std::string bounding = u.value("CapabilityBoundingSet", "unset");
  if (!words(bounding).empty()) die(2, "CapabilityBoundingSet=" + bounding + ": only the empty set is reproduced");
  // Dropping from the bounding set needs CAP_SETPCAP: before the user change.
  for (int cap = 0; cap <= last_capability(); ++cap)
    if (::prctl(PR_CAPBSET_DROP, cap, 0, 0, 0) != 0) die_errno("PR_CAPBSET_DROP " + std::to_string(cap));
  if (::setgroups(c.groups.size(), c.groups.data()) != 0) die_errno("setgroups");
  if (::setresgid(c.gid, c.gid, c.gid) != 0) die_errno("setresgid");
  // Leaving uid 0 clears the permitted and effective sets (capabilities(7)); the inheritable
  // set is cleared here, the ambient set too.
  if (::setresuid(c.uid, c.uid, c.uid) != 0) die_errno("setresuid");
  __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct none[_LINUX_CAPABILITY_U32S_3]{};
  if (::syscall(SYS_capset, &header, none) != 0) die_errno("capset");
  if (::prctl(PR_CAP_AMBIENT, PR_CAP_AMBIENT_CLEAR_ALL, 0, 0, 0) != 0) die_errno("PR_CAP_AMBIENT_CLEAR_ALL");
  if (u.yes("NoNewPrivileges") && ::prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) != 0) die_errno("PR_SET_NO_NEW_PRIVS");
  const std::string mask = u.value("UMask", "0022");
  ::umask(static_cast<mode_t>(std::stoul(mask, nullptr, 8)));
  if (::chdir("/") != 0) die_errno("chdir /");
}

// ---- seccomp ------------------------------------------------------------------------------

void add(scmp_filter_ctx ctx, std::uint32_t action, int nr, std::vector<scmp_arg_cmp> args, const char* what) {
  const int r = ::seccomp_rule_add_array(ctx, action, nr, static_cast<unsigned>(args.size()), args.data());
  if (r != 0) die(1, std::string("seccomp rule for ") + what + ": " + std::strerror(-r));
}

void load(scmp_filter_ctx ctx, const char* what) {
  const int r = ::seccomp_load(ctx);
  ::seccomp_release(ctx);
  if (r != 0) die(1, std::string("seccomp_load ") + what + ": " + std::strerror(-r));
}

scmp_filter_ctx allow_all() {
  scmp_filter_ctx ctx = ::seccomp_init(SCMP_ACT_ALLOW);
  if (!ctx) die(1, "seccomp_init");
  return ctx;
}

// RestrictAddressFamilies=: socket(2) with a family outside the list is denied. The allowed
// numbers are few and small: every other number up to the largest allowed is listed, then
// "greater than the largest".
void restrict_families(const Unit& u, std::uint32_t deny_family, std::string& summary) {
  std::set<int> allowed;
  for (const std::string& f : u.list("RestrictAddressFamilies")) {
    if (f.starts_with('~') || f == "none") die(2, "RestrictAddressFamilies=" + f + ": only an allow-list is reproduced");
    allowed.insert(family_named(f));
    summary += " " + f;
  }
  if (allowed.empty()) return;
  scmp_filter_ctx ctx = allow_all();
  for (int af = 0; af < *allowed.rbegin(); ++af)
    if (!allowed.contains(af)) add(ctx, deny_family, SCMP_SYS(socket), {SCMP_A0(SCMP_CMP_EQ, static_cast<scmp_datum_t>(af))}, "socket");
  add(ctx, deny_family, SCMP_SYS(socket), {SCMP_A0(SCMP_CMP_GT, static_cast<scmp_datum_t>(*allowed.rbegin()))}, "socket");
  load(ctx, "RestrictAddressFamilies=");
}

void deny_write_execute(std::uint32_t deny) {
  scmp_filter_ctx ctx = allow_all();
  constexpr scmp_datum_t wx = PROT_WRITE | PROT_EXEC;
  add(ctx, deny, SCMP_SYS(mmap), {SCMP_A2(SCMP_CMP_MASKED_EQ, wx, wx)}, "mmap");
  add(ctx, deny, SCMP_SYS(mprotect), {SCMP_A2(SCMP_CMP_MASKED_EQ, PROT_EXEC, PROT_EXEC)}, "mprotect");
  add(ctx, deny, SCMP_SYS(pkey_mprotect), {SCMP_A2(SCMP_CMP_MASKED_EQ, PROT_EXEC, PROT_EXEC)}, "pkey_mprotect");
  add(ctx, deny, SCMP_SYS(shmat), {SCMP_A2(SCMP_CMP_MASKED_EQ, SHM_EXEC, SHM_EXEC)}, "shmat");
  load(ctx, "MemoryDenyWriteExecute=");
}

void restrict_namespaces(std::uint32_t deny) {
  scmp_filter_ctx ctx = allow_all();
  for (const scmp_datum_t flag : {CLONE_NEWNS, CLONE_NEWUTS, CLONE_NEWIPC, CLONE_NEWUSER, CLONE_NEWPID, CLONE_NEWNET,
                                  CLONE_NEWCGROUP, CLONE_NEWTIME}) {
    add(ctx, deny, SCMP_SYS(unshare), {SCMP_A0(SCMP_CMP_MASKED_EQ, flag, flag)}, "unshare");
    add(ctx, deny, SCMP_SYS(clone), {SCMP_A0(SCMP_CMP_MASKED_EQ, flag, flag)}, "clone");
  }
  add(ctx, deny, SCMP_SYS(setns), {}, "setns");
  add(ctx, SCMP_ACT_ERRNO(ENOSYS), SCMP_SYS(clone3), {}, "clone3");
  load(ctx, "RestrictNamespaces=");
}

struct AllowList {
  int allowed = 0;
  std::vector<std::string> unknown;     // libseccomp has no number for them at all
  std::vector<std::string> other_arch;  // calls of other architectures only
};

// The allow-list itself, loaded last: after it, seccomp(2) itself may be denied.
AllowList allow_list(const std::set<std::string>& names, std::uint32_t deny) {
  scmp_filter_ctx ctx = ::seccomp_init(deny);
  if (!ctx) die(1, "seccomp_init");
  AllowList a;
  for (const std::string& n : names) {
    // __NR_SCMP_ERROR for a name libseccomp does not know; a negative pseudo-number for a
    // call this architecture does not have (socketcall, the *32 and *time64 variants).
    const int nr = ::seccomp_syscall_resolve_name(n.c_str());
    if (nr < 0) {
      (nr == __NR_SCMP_ERROR ? a.unknown : a.other_arch).push_back(n);
      continue;
    }
    add(ctx, SCMP_ACT_ALLOW, nr, {}, n.c_str());
    ++a.allowed;
  }
  load(ctx, "SystemCallFilter=");
  return a;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : " ") + x;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse_args(argc, argv);
  const Unit u = read_unit(o.unit);
  if (::geteuid() != 0) die(1, "must run as root (namespaces, mounts, then the unit's user)");
  if (u.value("SystemCallArchitectures") != "native")
    die(2, "SystemCallArchitectures=" + u.value("SystemCallArchitectures") + ": only native is reproduced");
  const std::set<std::string> names = allowed_names(u);  // before the sandbox: runs systemd-analyze
  const Credentials cred = credentials(u, o);
  const std::string error_name = u.value("SystemCallErrorNumber", "EPERM");
  const std::uint32_t deny = o.strict ? SCMP_ACT_KILL_PROCESS : SCMP_ACT_ERRNO(errno_named(error_name));
  const std::uint32_t deny_family = o.strict ? SCMP_ACT_KILL_PROCESS : SCMP_ACT_ERRNO(EAFNOSUPPORT);

  int ns = CLONE_NEWNS;
  std::string ns_names = "mnt";
  if (u.yes("ProtectHostname")) ns |= CLONE_NEWUTS, ns_names += " uts";
  if (u.yes("PrivateIPC")) ns |= CLONE_NEWIPC, ns_names += " ipc";
  if (::unshare(ns) != 0) die_errno("unshare");
  const std::vector<std::string> skipped_paths = set_up_mounts(u, o);
  drop_privileges(u, cred);

  std::string families;
  restrict_families(u, deny_family, families);
  if (u.yes("MemoryDenyWriteExecute")) deny_write_execute(deny);
  if (u.yes("RestrictNamespaces")) restrict_namespaces(deny);
  if (o.call_denied == "swapoff" && names.contains("swapoff")) die(1, "--call-denied: swapoff is allowed by this unit");
  const AllowList a = allow_list(names, deny);

  std::fprintf(stderr,
               "unit_sandbox: namespaces %s; uid %u gid %u, %zu supplementary groups (absent here: %s); "
               "ReadWritePaths absent here: %s; seccomp %s: %d syscalls allowed, %zu names skipped "
               "(%zu unknown to libseccomp: %s; %zu of other architectures only), families%s, otherwise %s\n",
               ns_names.c_str(), cred.uid, cred.gid, cred.groups.size(), joined(cred.missing_groups).c_str(),
               joined(skipped_paths).c_str(), o.strict ? "strict" : "as the unit", a.allowed,
               a.unknown.size() + a.other_arch.size(), a.unknown.size(), joined(a.unknown).c_str(), a.other_arch.size(),
               families.c_str(), o.strict ? "kill" : error_name.c_str());

  if (!o.call_denied.empty()) {
    const bool swap = o.call_denied == "swapoff";
    const long r = swap ? ::syscall(SYS_swapoff, "/nonexistent/unit-sandbox-swap") : ::socket(AF_NETLINK, SOCK_RAW, 0);
    std::fprintf(stderr, "unit_sandbox: %s returned %ld (%s)\n", swap ? "swapoff" : "socket(AF_NETLINK)", r < 0 ? -1L : r,
                 r < 0 ? ::strerrorname_np(errno) : "allowed");
    // _Exit: no exit-time handlers run inside the filter (LeakSanitizer's check in the
    // sanitize preset would ptrace(2), which the unit denies, and fail the self-test).
    std::_Exit(r < 0 ? 0 : 1);
  }
  std::vector<std::string> env{"PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin", "HOME=" + cred.home,
                               "USER=" + cred.name, "LOGNAME=" + cred.name, "SHELL=" + cred.shell};
  // A command built with the sanitizers (the sanitize preset) keeps its runtime's options,
  // less LeakSanitizer: its exit-time check stops the process's threads with ptrace(2) from
  // a helper task, a call no group of the unit's filter allows (strict mode kills that task
  // and the check then waits for ever). Leaks are checked where physiod runs unsandboxed.
  const char* asan = std::getenv("ASAN_OPTIONS");
  env.push_back(std::string("ASAN_OPTIONS=") + (asan ? std::string(asan) + ":" : std::string()) + "detect_leaks=0");
  if (const char* ubsan = std::getenv("UBSAN_OPTIONS")) env.push_back(std::string("UBSAN_OPTIONS=") + ubsan);
  std::vector<char*> envp, args;
  for (std::string& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<std::string> command = o.command;
  for (std::string& c : command) args.push_back(c.data());
  args.push_back(nullptr);
  ::execve(args[0], args.data(), envp.data());
  die_errno("execve " + command.front());
}
