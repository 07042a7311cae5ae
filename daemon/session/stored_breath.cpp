// A breath as stored and back (see stored_breath.h).
#include "daemon/session/stored_breath.h"

namespace physiod::daemon::session {

db::StoredBreath stored_breath(const signal::BreathRecord& b, std::int64_t session_id, std::int64_t seq, double t_s,
                               db::BreathVerdict verdict) {
  db::StoredBreath r;
  r.session_id = session_id;
  r.seq = seq;
  r.t_s = t_s;
  r.analyser_t_s = b.t_s;
  r.vo2_ml_min = b.vo2_ml_min;
  r.vco2_ml_min = b.vco2_ml_min;
  r.hr_bpm = b.hr_bpm;
  r.rf_bpm = b.rf_bpm;
  r.vt_l = b.vt_l;
  r.ve_l_min = b.ve_l_min;
  r.rer = b.rer;
  r.feo2_pct = b.feo2_pct;
  r.feco2_pct = b.feco2_pct;
  r.flags = b.flags;
  r.verdict = verdict;
  return r;
}

signal::BreathRecord breath_record(const db::StoredBreath& b, std::int64_t received_ns) {
  signal::BreathRecord r;
  r.t_s = b.analyser_t_s.value_or(0.0);
  r.received_ns = received_ns;
  r.vo2_ml_min = b.vo2_ml_min;
  r.vco2_ml_min = b.vco2_ml_min;
  r.hr_bpm = b.hr_bpm;
  r.rf_bpm = b.rf_bpm;
  r.vt_l = b.vt_l;
  r.ve_l_min = b.ve_l_min;
  r.rer = b.rer;
  r.feo2_pct = b.feo2_pct;
  r.feco2_pct = b.feco2_pct;
  r.flags = b.flags;
  return r;
}

}  // namespace physiod::daemon::session
