// Whether a calibration reference request is consistent (see calibration_reference.h):
// apart from the reference's computation, so that the request parsers (and the HTTP fuzz
// target) need not link WMM-2025.
#include "api/calibration_reference.h"

namespace physiod::api {

std::string reference_request_error(const ReferenceRequest& r, const ReferenceNames& n) {
  const bool located = r.lat_deg || r.lon_deg || r.alt_m || r.date;
  const bool stated = r.field_uT || r.inclination_deg;
  if (located && stated)
    return "give the location (" + n.lat + "/" + n.lon + ") or the field (" + n.field_uT + "/" + n.inclination_deg +
           "), not both";
  if (located && (!r.lat_deg || !r.lon_deg)) return n.lat + " and " + n.lon + " go together";
  if (stated && (!r.field_uT || !r.inclination_deg)) return n.field_uT + " and " + n.inclination_deg + " go together";
  if (r.g_mps2 && located) return n.g_mps2 + " is for a stated field; with " + n.lat + " the normal gravity is used";
  return {};
}

}  // namespace physiod::api
