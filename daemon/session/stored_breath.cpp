// A breath as stored and back (see stored_breath.h).
#include "daemon/session/stored_breath.h"

namespace physiod::daemon::session {
namespace {

// The channels the record and the row share, under the same names.
template <class From, class To>
void copy_channels(const From& f, To& t) {
  t.vo2_ml_min = f.vo2_ml_min;
  t.vco2_ml_min = f.vco2_ml_min;
  t.hr_bpm = f.hr_bpm;
  t.rf_bpm = f.rf_bpm;
  t.vt_l = f.vt_l;
  t.ve_l_min = f.ve_l_min;
  t.rer = f.rer;
  t.feo2_pct = f.feo2_pct;
  t.feco2_pct = f.feco2_pct;
  t.flags = f.flags;
}

}  // namespace

db::StoredBreath stored_breath(const signal::BreathRecord& b, std::int64_t session_id, std::int64_t seq, double t_s,
                               db::BreathVerdict verdict) {
  db::StoredBreath r;
  r.session_id = session_id;
  r.seq = seq;
  r.t_s = t_s;
  r.analyser_t_s = b.t_s;
  copy_channels(b, r);
  r.verdict = verdict;
  return r;
}

signal::BreathRecord breath_record(const db::StoredBreath& b, std::int64_t received_ns) {
  signal::BreathRecord r;
  r.t_s = b.analyser_t_s.value_or(0.0);
  r.received_ns = received_ns;
  copy_channels(b, r);
  return r;
}

}  // namespace physiod::daemon::session
