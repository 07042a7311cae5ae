// The simulators' truth record (see simulation_truth.h).
#include "daemon/simulation_truth.h"

#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "api/json_text.h"

namespace physiod::daemon {

SimulationTruth::SimulationTruth(const std::string& path) : file_(std::fopen(path.c_str(), "w"), &std::fclose) {
  if (!file_) throw std::runtime_error("cannot write the simulation truth " + path + ": " + std::strerror(errno));
}

void SimulationTruth::plan(std::int64_t start_ns, std::int64_t end_ns, ExercisePhase phase) {
  line(api::json_text(nlohmann::ordered_json{
      {"class", "plan"}, {"start_ns", start_ns}, {"end_ns", end_ns}, {"phase", std::string(to_string(phase))}}));
}

void SimulationTruth::breath(std::int64_t sent_ns, const signal::BreathRecord& b) {
  nlohmann::ordered_json j{{"class", "breath"}, {"sent_ns", sent_ns}, {"t_s", b.t_s}};
  auto put = [&j](const char* name, const std::optional<double>& v) { j[name] = v ? nlohmann::json(*v) : nullptr; };
  put("vo2_ml_min", b.vo2_ml_min);
  put("vco2_ml_min", b.vco2_ml_min);
  put("hr_bpm", b.hr_bpm);
  line(api::json_text(j));
}

void SimulationTruth::line(const std::string& text) {
  std::lock_guard lock(mutex_);
  std::fputs(text.c_str(), file_.get());
  std::fputc('\n', file_.get());
  std::fflush(file_.get());
}

}  // namespace physiod::daemon
