// The session routes' wire form (see session_json.h).
#include "api/session_json.h"

#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>

#include "api/athlete_json.h"
#include "api/body_fields.h"
#include "api/target.h"
#include "model/text/utc_time.h"
#include "model/text/utf8.h"

namespace physiod::api {
namespace {

constexpr std::size_t kMaxNameBytes = 200;  // the athlete's name (athlete_json.cpp), as a list's filter
// A client_utc outside these years is a phone whose clock is not set either (1970, 2000)
// or mistyped: physiod was written in 2026, and a session's UTC before 2025 cannot be.
constexpr int kFirstPlausibleYear = 2025;
constexpr int kLastPlausibleYear = 2099;

BodyError shape(std::string message) { return shape_error(std::move(message)); }
BodyError impossible(std::string message) { return impossible_error(std::move(message)); }

nlohmann::json summary_json(const SessionSummary& m) {
  nlohmann::json problems = nlohmann::json::array();
  for (const DeviceProblem& p : m.device_problems)
    problems.push_back({{"t_s", p.t_s}, {"device", p.device}, {"state", p.state}, {"message", p.message}});
  return {{"duration_s", m.duration_s},
          {"periods", m.periods},
          {"cues", {{"given", m.cues_given}, {"followed", m.cues_followed}, {"not_followed", m.cues_not_followed}}},
          {"time_in_zone_s", {{"below", m.below_zone_s}, {"in", m.in_zone_s}, {"above", m.above_zone_s}}},
          {"device_problems", {{"count", m.device_problem_count}, {"events", std::move(problems)}}}};
}

}  // namespace

std::variant<SessionStart, BodyError> parse_session_start(std::string_view body) {
  const auto parsed = parse_body_object(body);
  if (const BodyError* e = std::get_if<BodyError>(&parsed)) return *e;
  const nlohmann::json& j = std::get<nlohmann::json>(parsed);
  if (std::optional<BodyError> e = refuse_unknown_members(j, {"athlete", "athlete_id", "client_utc"}, "")) return *e;
  SessionStart s;
  const auto a = j.find("athlete");
  const auto id = j.find("athlete_id");
  const bool inline_athlete = a != j.end() && !a->is_null(), stored = id != j.end() && !id->is_null();
  if (inline_athlete == stored)
    return shape("either athlete_id (a stored athlete) or athlete (a new one: an object) is needed, not both");
  if (stored) {
    if (!id->is_number_integer() || id->get<std::int64_t>() <= 0)
      return shape("athlete_id must be an athlete's id (a positive whole number)");
    s.athlete_id = id->get<std::int64_t>();
  } else {
    if (!a->is_object()) return shape("athlete must be an object");
    auto fields = parse_athlete_fields(*a, "athlete.");
    if (BodyError* e = std::get_if<BodyError>(&fields)) return *e;
    s.athlete = std::get<AthleteFields>(std::move(fields));
    if (!s.athlete->age_years && !s.athlete->birth_year && !s.athlete->hr_max_bpm)
      return shape("athlete.age_years, athlete.birth_year or athlete.hr_max_bpm is needed: the zone is a fraction of HRmax");
  }
  if (const auto c = j.find("client_utc"); c != j.end() && !c->is_null()) {
    const std::optional<std::chrono::system_clock::time_point> t =
        c->is_string() ? text::parse_utc_text(c->get<std::string>()) : std::nullopt;
    if (!t) return shape("client_utc must be an RFC 3339 time such as 2026-12-18T09:30:00Z (got " + c->dump() + ")");
    const int year = static_cast<int>(std::chrono::year_month_day(std::chrono::floor<std::chrono::days>(*t)).year());
    if (year < kFirstPlausibleYear || year > kLastPlausibleYear)
      return impossible("client_utc " + c->get<std::string>() + " is not a plausible time (years " +
                        std::to_string(kFirstPlausibleYear) + " to " + std::to_string(kLastPlausibleYear) + ")");
    s.client_utc = *t;
  }
  return s;
}

namespace {

// The session's stored record as it is (its own object), or null if it is not JSON.
nlohmann::json calibration_of(const SessionView& s) {
  nlohmann::json j = nlohmann::json::parse(s.calibration_json, nullptr, false);
  return j.is_discarded() ? nlohmann::json(nullptr) : j;
}

}  // namespace

nlohmann::json to_json(const SessionView& s) {
  const auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  return {{"id", s.id},
          {"state", s.state},
          {"started_utc", s.started_utc},
          {"ended_utc", s.ended_utc ? nlohmann::json(*s.ended_utc) : nlohmann::json(nullptr)},
          {"clock_synchronized", s.clock_synchronized ? nlohmann::json(*s.clock_synchronized) : nlohmann::json(nullptr)},
          {"started_utc_source", s.started_utc_source.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.started_utc_source)},
          {"athlete",
           {{"id", s.athlete_id ? nlohmann::json(*s.athlete_id) : nlohmann::json(nullptr)},
            {"name", s.athlete},
            {"age_years", opt(s.age_years)},
            {"mass_kg", opt(s.mass_kg)},
            {"hr_max_bpm", opt(s.hr_max_bpm)},
            {"hr_max_source", s.hr_max_source}}},
          {"software_version", s.software_version},
          {"calibration", calibration_of(s)},
          {"stored", {{"breaths", s.breaths}, {"vo2_sum_ml_min", s.vo2_sum_ml_min}, {"events", s.events},
                      {"last_seq", s.last_seq}}},
          {"summary", summary_json(s.summary)}};
}

std::variant<SessionQuery, BodyError> parse_session_query(std::string_view raw_query) {
  SessionQuery q;
  q.limit = kSessionPageDefault;
  const auto value = [&](std::string_view name) -> std::variant<std::monostate, std::string, BodyError> {
    const std::optional<std::string_view> raw = raw_query_parameter(raw_query, name);
    if (!raw) return std::monostate{};
    std::optional<std::string> decoded = percent_decode(*raw);
    if (!decoded || !text::is_valid_utf8(*decoded))
      return shape("query parameter " + std::string(name) + " is not percent-encoded UTF-8");
    return std::move(*decoded);
  };
  const auto whole = [](const std::string& v, long long lo, long long hi) -> std::optional<long long> {
    long long n = 0;
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
    if (ec != std::errc() || end != v.data() + v.size() || n < lo || n > hi) return std::nullopt;
    return n;
  };
  const auto time = [](const std::string& v) { return text::parse_utc_text(v); };
  for (std::string_view name : {"limit", "before", "athlete", "from", "to"}) {
    auto v = value(name);
    if (const BodyError* e = std::get_if<BodyError>(&v)) return *e;
    const std::string* given = std::get_if<std::string>(&v);
    if (!given) continue;
    if (name == "limit") {
      const auto n = whole(*given, 1, kSessionPageMax);
      if (!n) return shape("query parameter limit must be a whole number from 1 to " + std::to_string(kSessionPageMax));
      q.limit = static_cast<int>(*n);
    } else if (name == "before") {
      const auto n = whole(*given, 1, std::numeric_limits<std::int64_t>::max());
      if (!n) return shape("query parameter before must be a session id (a positive whole number)");
      q.before = *n;
    } else if (name == "athlete") {
      if (given->empty() || given->size() > kMaxNameBytes)
        return shape("query parameter athlete must be a name of 1 to " + std::to_string(kMaxNameBytes) + " bytes");
      q.athlete = *given;
    } else {
      const auto t = time(*given);
      if (!t) return shape("query parameter " + std::string(name) + " must be an RFC 3339 time such as 2026-12-18T09:30:00Z");
      (name == "from" ? q.from : q.to) = *t;
    }
  }
  return q;
}

nlohmann::json to_json(const SessionPage& page) {
  nlohmann::json list = nlohmann::json::array();
  for (const SessionView& s : page.sessions) list.push_back(to_json(s));
  return {{"sessions", std::move(list)},
          {"next_before", page.next_before ? nlohmann::json(*page.next_before) : nlohmann::json(nullptr)}};
}

}  // namespace physiod::api
