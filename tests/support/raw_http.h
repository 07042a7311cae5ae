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

// The same to another of this machine's addresses (a peer the server does not see as
// loopback when it is not 127.x).
RawReply raw_exchange_at(const std::string& ipv4, int port, const std::string& request_bytes,
                         std::chrono::milliseconds timeout = std::chrono::milliseconds(3000),
                         AfterSend after = AfterSend::keep_open);

// An IPv4 address of an interface of this machine that is up and not loopback; empty
// when it has none.
std::string non_loopback_ipv4();

// GET path with Connection: close.
RawReply raw_get(int port, const std::string& target);

// The bytes of one request with Connection: close: its Authorization header when one is
// given ("Bearer T"), a JSON body (Content-Type application/json) when one is given.
std::string request_bytes(const std::string& method, const std::string& target, const std::string& authorization,
                          const std::string& body = {});

// A chunked body (RFC 9112 section 7.1) decoded; what follows a malformed size is dropped.
std::string dechunked(const std::string& body);

}  // namespace physiod::test
