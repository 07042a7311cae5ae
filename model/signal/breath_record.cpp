// Names and accessors of a breath record's quantities (see breath_record.h).
#include "model/signal/breath_record.h"

namespace physiod::signal {
namespace {

// The member that holds quantity q, for a record and a const record.
template <class Breath>
auto& member(Breath& b, BreathQuantity q) {
  switch (q) {
    case BreathQuantity::vo2_ml_min:
      return b.vo2_ml_min;
    case BreathQuantity::vco2_ml_min:
      return b.vco2_ml_min;
    case BreathQuantity::hr_bpm:
      return b.hr_bpm;
    case BreathQuantity::rf_bpm:
      return b.rf_bpm;
    case BreathQuantity::vt_l:
      return b.vt_l;
    case BreathQuantity::ve_l_min:
      break;
  }
  return b.ve_l_min;
}

}  // namespace

std::string_view quantity_name(BreathQuantity q) {
  switch (q) {
    case BreathQuantity::vo2_ml_min:
      return "vo2_ml_min";
    case BreathQuantity::vco2_ml_min:
      return "vco2_ml_min";
    case BreathQuantity::hr_bpm:
      return "hr_bpm";
    case BreathQuantity::rf_bpm:
      return "rf_bpm";
    case BreathQuantity::vt_l:
      return "vt_l";
    case BreathQuantity::ve_l_min:
      return "ve_l_min";
  }
  return "";
}

std::optional<double>& value(BreathRecord& b, BreathQuantity q) { return member(b, q); }
const std::optional<double>& value(const BreathRecord& b, BreathQuantity q) { return member(b, q); }

}  // namespace physiod::signal
