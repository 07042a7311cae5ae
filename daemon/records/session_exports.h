// A stored session's downloads (GET /api/v1/sessions/{id}/breaths.csv, .../session.csv,
// .../events) and the rows of the athlete's export, read from the store in short
// transactions (db/session_reader.h). A live session's export is what is committed so far,
// its state beside it (ExportReply::session_state). Reads only; the server's thread.
//
// breaths.csv: the session CSV (DESIGN.md contract; model/signal/session_csv.h) of the
//   stored record as it is: a row per phase change (phase = the identification input code,
//   level keeping the flight's, identification_input() of model/common/exercise_phase.h;
//   phase_name its name), with rest's code at t = 0 (a session starts at rest), and a row
//   per breath at its receive time (every value the analyser gave, analyser_t_s its own
//   clock, verdict kept / outlier / invalid, flags joined by ';'). `physio fit` reads it as
//   it is; it fits every breath, outliers included, on the phase changes as detected.
// session.csv: the identification grid the whole-session models were fitted on, stored at
//   the session's end (db/rows.h StoredGrid): `physio fit` on it gives those models again.
//   None before the end (409) or for an interrupted session (404).
// events: {"session_id", "state", "events": [{"seq", "t_s", "class", "payload"}]}, every
//   stored event in seq order (phases, strides, cues, devices, markers, ...).
// models: {"session_id", "state", "models": [{"seq", "output", "kind", "model", "options"}],
//   "live": [the latest live snapshot of each output: {"seq", "t_s", "output", "state",
//   "counters", "model"}]}: the end-of-session models with the physio fit options that
//   reproduce them from session.csv, and the live models as they last stood.
// models/vo2, models/vco2: the output's fitted-model JSON of DESIGN.md exactly (physio
//   predict --model reads it): the whole-session model once the session has ended, the
//   latest live model before; 404 when there is neither.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>

#include "api/backend.h"
#include "db/database.h"
#include "db/rows.h"

namespace physiod::daemon::records {

api::ExportReply export_session(const db::Database& db, std::int64_t session_id, api::SessionExport what);

// The rows as the athlete's export writes them.
nlohmann::ordered_json breath_json(const db::StoredBreath& b);
nlohmann::ordered_json event_json(std::int64_t seq, double t_s, const std::string& event_class,
                                  const std::string& payload_json);

}  // namespace physiod::daemon::records
