// What a watch client may send (GET /api/v1/watch, a WebSocket): one JSON object per text
// message with a "class", answered on the same connection. The watch is otherwise one-way
// (the daemon's frames, watch_hub.h); a message is a question about the connection itself,
// never a write: a write goes through the REST API, which checks its body and its token.
//   {"class": "ping", "id": ANY}  ->  {"class": "pong", "id": ANY}   (id optional, echoed)
//   {"class": "watch", "imu": false, "model": true}  ->  {"class": "watch", "imu": false, ...}
//     switches the named frame classes off or on for this connection (watch_selection.h)
//     and answers with every class's setting in force; {"class": "watch"} alone asks.
//     A member that is not a selectable class, or not a boolean, is an error naming it,
//     and the selection is left as it was (all of the message or nothing).
// Anything else (not JSON, not an object, no "class", an unknown class, a binary message)
// is answered with {"class": "error", "message": ...} and the connection is kept, as
// gpsd answers a bad ?WATCH with an ERROR object. A pure function: no I/O.
#pragma once

#include <string>
#include <string_view>

#include "api/watch_selection.h"

namespace physiod::api {

// The frame that answers a client's message (`text`: whether it came as a text message);
// a "watch" message changes `selection`.
WatchFrame watch_reply(std::string_view message, bool text, WatchSelection& selection);

}  // namespace physiod::api
