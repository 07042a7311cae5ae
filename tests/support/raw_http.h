// Byte-exact HTTP exchanges for tests: send exactly these bytes, read until the
// server closes (or the timeout), and split the reply into status, headers, body.
#pragma once

#include <chrono>
#include <string>

namespace physiod::test {

struct RawReply {
  int status = 0;          // 0 when nothing parseable came back
  std::string headers;     // raw header block
  std::string body;
};

// After the bytes are sent: keep the sending side open, or shut it (the server then
// reads the end of the stream, as from a client that sent all it had).
enum class AfterSend { keep_open, half_close };

RawReply raw_exchange(int port, const std::string& request_bytes,
                      std::chrono::milliseconds timeout = std::chrono::milliseconds(3000),
                      AfterSend after = AfterSend::keep_open);

// GET path with Connection: close.
RawReply raw_get(int port, const std::string& target);

}  // namespace physiod::test
