// The athletes' and markers' wire form (see athlete_json.h).
#include "api/athlete_json.h"

#include "api/body_fields.h"

namespace physiod::api {
namespace {

// The plausible ranges of the athlete's numbers (the protocol controller's own checks,
// model/protocol/controller.h, refuse the same ones later; refusing here names the member).
constexpr NumberRange kBirthYear{"birth_year", 1900.0, 2100.0};
constexpr NumberRange kAge{"age_years", 10.0, 100.0};
constexpr NumberRange kMass{"mass_kg", 20.0, 300.0};
constexpr NumberRange kHrMax{"hr_max_bpm", 100.0, 240.0};
constexpr std::size_t kMaxNameBytes = 200;
constexpr std::size_t kMaxNotesBytes = 4000;  // a page of notes; the body limit is far above
constexpr std::size_t kMaxMarkerBytes = 500;
// A marker's time: a session lasts 12 minutes plus its recovery; a day bounds any session.
constexpr NumberRange kMarkerTime{"t_s", 0.0, 86400.0};

nlohmann::json optional_json(const auto& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

}  // namespace

std::variant<AthleteFields, BodyError> parse_athlete_fields(const nlohmann::json& a, std::string_view prefix) {
  if (std::optional<BodyError> e = refuse_unknown_members(
          a, {"name", "birth_year", "age_years", "mass_kg", "hr_max_bpm", "notes"}, prefix))
    return *e;
  AthleteFields f;
  if (std::optional<BodyError> e = read_text(a, "name", prefix, 1, kMaxNameBytes, true, f.name)) return *e;
  if (std::optional<BodyError> e = read_whole(a, kBirthYear, prefix, f.birth_year)) return *e;
  for (const auto& [range, out] :
       {std::pair{&kAge, &f.age_years}, std::pair{&kMass, &f.mass_kg}, std::pair{&kHrMax, &f.hr_max_bpm}})
    if (std::optional<BodyError> e = read_number(a, *range, prefix, *out)) return *e;
  if (f.birth_year && f.age_years)
    return impossible_error(std::string(prefix) + "birth_year and " + std::string(prefix) +
                            "age_years are both given: send one");
  if (std::optional<BodyError> e = read_text(a, "notes", prefix, 0, kMaxNotesBytes, false, f.notes)) return *e;
  return f;
}

std::variant<AthleteFields, BodyError> parse_athlete_body(std::string_view body) {
  auto j = parse_body_object(body);
  if (BodyError* e = std::get_if<BodyError>(&j)) return *e;
  return parse_athlete_fields(std::get<nlohmann::json>(j), "");
}

nlohmann::json to_json(const AthleteView& a) {
  return {{"id", a.id},
          {"name", a.fields.name},
          {"birth_year", optional_json(a.fields.birth_year)},
          {"age_years", optional_json(a.fields.age_years)},
          {"mass_kg", optional_json(a.fields.mass_kg)},
          {"hr_max_bpm", optional_json(a.fields.hr_max_bpm)},
          {"hr_max_source", a.hr_max_source.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.hr_max_source)},
          {"notes", a.fields.notes},
          {"created_utc", a.created_utc},
          {"sessions", a.sessions}};
}

nlohmann::json to_json(const std::vector<AthleteView>& athletes) {
  nlohmann::json list = nlohmann::json::array();
  for (const AthleteView& a : athletes) list.push_back(to_json(a));
  return {{"athletes", std::move(list)}};
}

std::variant<MarkerRequest, BodyError> parse_marker(std::string_view body) {
  auto parsed = parse_body_object(body);
  if (BodyError* e = std::get_if<BodyError>(&parsed)) return *e;
  const nlohmann::json& j = std::get<nlohmann::json>(parsed);
  if (std::optional<BodyError> e = refuse_unknown_members(j, {"text", "t_s"}, "")) return *e;
  MarkerRequest m;
  if (std::optional<BodyError> e = read_text(j, "text", "", 1, kMaxMarkerBytes, true, m.text)) return *e;
  if (std::optional<BodyError> e = read_number(j, kMarkerTime, "", m.t_s)) return *e;
  return m;
}

nlohmann::json to_json(const MarkerView& m) {
  return {{"session_id", m.session_id}, {"t_s", m.t_s}, {"text", m.text}};
}

}  // namespace physiod::api
