// A watch client's classes (see watch_selection.h).
#include "api/watch_selection.h"

namespace physiod::api {

nlohmann::ordered_json WatchSelection::to_json() const {
  nlohmann::ordered_json j{{"class", to_string(WatchClass::watch)}};
  for (std::size_t i = 0; i < kSelectableClasses; ++i) {
    const auto c = static_cast<WatchClass>(i);
    j[std::string(to_string(c))] = wants(c);
  }
  return j;
}

}  // namespace physiod::api
