// The state folder made ready (see state_folder.h).
#include "daemon/state_folder.h"

#include <unistd.h>

#include <system_error>

#include "drivers/device_access.h"

namespace physiod::daemon {
namespace fs = std::filesystem;

std::string prepare_state_folder(const fs::path& folder) {
  const std::string user = drivers::effective_user_name();
  std::error_code ec;
  if (!fs::exists(folder, ec)) {
    fs::create_directories(folder, ec);
    if (ec) {
      // The nearest folder that exists is the one that refused.
      fs::path parent = folder.parent_path();
      while (!parent.empty() && parent != parent.root_path() && !fs::exists(parent)) parent = parent.parent_path();
      const std::string where = drivers::node_description(parent.string());
      return "cannot create the state folder " + folder.string() + ": " + ec.message() +
             (where.empty() ? std::string() : " (" + where + "; physiod runs as " + user + ")") +
             "; create it for that user ('install -d -o " + user + " -m 0700 " + folder.string() +
             "') or set 'database' elsewhere";
    }
    return {};
  }
  if (!fs::is_directory(folder, ec)) return "the state folder " + folder.string() + " is not a folder";
  // access(2) answers for the real uid, which is physiod's (it never changes its ids).
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    const std::error_code why(errno, std::generic_category());
    return "the state folder " + folder.string() + " is not writable by the user physiod runs as (" + user +
           "): " + why.message() + " (" + drivers::node_description(folder.string()) + "); run 'chown " + user + " " +
           folder.string() + "' or set 'database' elsewhere";
  }
  return {};
}

}  // namespace physiod::daemon
