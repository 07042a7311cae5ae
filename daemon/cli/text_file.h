// Whole-file text input and all-or-nothing output for physio subcommands: a command that
// fails must not leave a partial output file, so output goes to a temporary file in the
// destination's folder (same file system) and is renamed over the destination at the end.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>

namespace physiod::cli {

// The whole file ('-': the stream `in`), or nullopt with the reason in `error`
// ("cannot read 'x': No such file or directory", "... is a directory").
std::optional<std::string> read_input_file(const std::string& path, std::istream& in, std::string& error);

// Writes `text` to `path` ('-': the stream `out`) through a temporary sibling file and
// rename(2): readers see the old file or the whole new one, and on failure nothing is
// left behind. false with the reason in `error`.
bool write_file_atomically(const std::string& path, std::string_view text, std::ostream& out, std::string& error);

}  // namespace physiod::cli
