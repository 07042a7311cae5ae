// The API token's file in physiod's state folder: read it (refusing one that others may
// read), or create it with a new random token. physio reads it with the same rules.
#pragma once

#include <filesystem>
#include <string>

namespace physiod::daemon {

// The token file's name in the state folder (the database's folder: api_token.h).
inline constexpr const char* kTokenFileName = "token";

enum class TokenFileStatus { ok, missing, refused };

struct TokenFile {
  TokenFileStatus status = TokenFileStatus::missing;
  std::string token;    // ok: the file's first line, without its line break
  std::string message;  // missing, refused: one line naming the file, with the fix when there is one
};

// Refused: a file with any group or other permission bit (mode & 077: anyone else could
// read the secret or, with write, plant one), with "run 'chmod 600 FILE'"; not a regular
// file; unreadable; or a content that is not a token (api/bearer.h's syntax).
TokenFile read_token_file(const std::filesystem::path& file);

// A new random token in `file`, mode 0600 whatever the umask, written whole or not at
// all: a temporary file in the same folder, fsynced, renamed over `file`, and the folder
// fsynced (a power cut leaves the old state or the new, never half a token). Refused
// with the system's reason when it cannot be written.
TokenFile create_token_file(const std::filesystem::path& file);

}  // namespace physiod::daemon
