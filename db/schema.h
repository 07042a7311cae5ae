// The versioned schema: migration N takes a database from version N-1 to N.
// Append new migrations at the end; never edit one that has shipped.
#pragma once

#include <span>
#include <string_view>

namespace physiod::db {

struct Migration {
  int version;
  std::string_view description;
  std::string_view sql;
};

std::span<const Migration> migrations();

// The newest schema version this build knows.
int latest_schema_version();

}  // namespace physiod::db
