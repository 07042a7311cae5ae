// What a watch client may send (GET /api/v1/watch, a WebSocket): one JSON object per text
// message with a "class", answered on the same connection. The watch is otherwise one-way
// (the daemon's frames, watch_hub.h); a message is a question about the connection itself,
// never a write: a write goes through the REST API, which checks its body and its token.
//   {"class": "ping", "id": ANY}  ->  {"class": "pong", "id": ANY}   (id optional, echoed)
// Anything else (not JSON, not an object, no "class", an unknown class, a binary message)
// is answered with {"class": "error", "message": ...} and the connection is kept, as
// gpsd answers a bad ?WATCH with an ERROR object. A pure function: no I/O.
#pragma once

#include <string>
#include <string_view>

namespace physiod::api {

// The frame that answers a client's message (`text`: whether it came as a text message).
std::string watch_reply(std::string_view message, bool text);

}  // namespace physiod::api
