// Whole-file text input and all-or-nothing output for physio subcommands: a command that
// fails must not leave a partial output file, so output to a regular file goes to a
// temporary file in the destination's folder (same file system), is fsync'd and renamed
// over the destination at the end. Anything else (stdout as '-', a character device such
// as /dev/null, a FIFO, a terminal) is written straight: renaming over it would replace a
// device node with a regular file (as root, /dev/null itself).
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>

namespace physiod::cli {

// The whole file ('-': the stream `in`), or nullopt with the reason in `error`
// ("cannot read 'x': No such file or directory", "... is a directory").
std::optional<std::string> read_input_file(const std::string& path, std::istream& in, std::string& error);

// Writes `text` to `path` ('-': the stream `out`). A new or regular file: through a
// temporary sibling, fsync(2) and rename(2), so readers see the old file or the whole new
// one and a failure leaves nothing behind (a symbolic link is followed: its target is
// replaced, the link kept). Any other existing file: opened for writing and written
// straight. A folder is refused. false with the reason in `error`.
bool write_file_atomically(const std::string& path, std::string_view text, std::ostream& out, std::string& error);

}  // namespace physiod::cli
