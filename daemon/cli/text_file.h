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

// An output file written in pieces (a download), with the guarantees of
// write_file_atomically below: nothing is visible at `path` until commit(), and an
// OutputFile destroyed without it leaves nothing behind. Move-only.
class OutputFile {
 public:
  // Opens `path` for output ('-': the stream `out`); nullopt with the reason in `error`.
  static std::optional<OutputFile> open(const std::string& path, std::ostream& out, std::string& error);
  OutputFile(OutputFile&& other) noexcept;
  OutputFile& operator=(OutputFile&&) = delete;
  ~OutputFile();

  bool write(std::string_view piece, std::string& error);
  // A regular file: fsync(2), then rename(2) over the destination.
  bool commit(std::string& error);

 private:
  OutputFile(std::string path, std::ostream* out, int fd, std::string tmp)
      : path_(std::move(path)), out_(out), fd_(fd), tmp_(std::move(tmp)) {}
  bool fail(const std::string& what, int err, std::string& error);

  std::string path_;     // as given, for messages
  std::ostream* out_;    // '-': the stream; else nullptr
  int fd_ = -1;          // the file being written (the temporary one, or a device in place)
  std::string tmp_;      // the temporary file, renamed over target_ by commit(); empty: written in place
  std::string target_;   // what commit() replaces (a symbolic link's target)
};

// Writes `text` to `path` ('-': the stream `out`). A new or regular file: through a
// temporary sibling, fsync(2) and rename(2), so readers see the old file or the whole new
// one and a failure leaves nothing behind (a symbolic link is followed: its target is
// replaced, the link kept). Any other existing file: opened for writing and written
// straight. A folder is refused. false with the reason in `error`.
bool write_file_atomically(const std::string& path, std::string_view text, std::ostream& out, std::string& error);

}  // namespace physiod::cli
