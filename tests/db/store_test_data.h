// Simulated session data for the store tests: one second of session at a time (one raw
// IMU chunk of 1125 samples, a breath every third second, two events), numbered with one
// seq counter as the pipeline numbers them.
#pragma once

#include <cstdint>
#include <string>

#include "db/imu_chunk.h"
#include "db/rows.h"
#include "db/store_writer.h"

namespace physiod::test {

inline constexpr int kImuRateHz = 1125;        // the ICM-20948 output rate of the pipeline
inline constexpr int kBreathEverySeconds = 3;  // ~20 breaths/min

struct SimulatedSession {
  std::int64_t session_id = 0;
  std::int64_t seq = 0;
  int breaths = 0;
  int events = 0;
  int imu_accepted = 0;
  int imu_refused = 0;

  db::StoredImuChunk imu_chunk(int second) {
    db::ImuChunk c;
    c.scale = {2, 3, 9.80665 / 4096.0, 0.00106422515, 0.15, 1.0 / 333.87, 21.0};
    c.samples.resize(kImuRateHz);
    for (int i = 0; i < kImuRateHz; ++i) {
      auto& s = c.samples[static_cast<std::size_t>(i)];
      s.t_ns = static_cast<std::int64_t>(second) * 1'000'000'000 + static_cast<std::int64_t>(i) * 888'889;
      s.sequence = static_cast<std::uint64_t>(second * kImuRateHz + i);
      s.accel_counts[2] = static_cast<std::int16_t>(4096 + (i % 50));
      s.gyro_counts[0] = static_cast<std::int16_t>(second - i);
    }
    return {session_id,
            ++seq,
            static_cast<double>(second),
            db::kImuChunkFormatVersion,
            static_cast<std::uint32_t>(kImuRateHz),
            db::encode_imu_chunk(c)};
  }

  // Pushes one second of data; IMU chunks may be refused (counted), the rest never.
  void push_second(db::StoreWriter& w, int second, bool with_imu = true) {
    if (with_imu) {
      if (w.push_imu(imu_chunk(second)))
        ++imu_accepted;
      else
        ++imu_refused;
    }
    if (second % kBreathEverySeconds == 0) {
      db::StoredBreath b;
      b.session_id = session_id;
      b.seq = ++seq;
      b.t_s = second + 0.25;
      b.analyser_t_s = second + 0.05;
      b.vo2_ml_min = 1000.0 + second;
      b.vco2_ml_min = 900.0 + second;
      b.rf_bpm = 20.0;
      w.push(b);
      ++breaths;
    }
    w.push(db::StoredEvent{session_id, ++seq, second + 0.5, "phase", R"({"phase":"ascending"})"});
    w.push(db::StoredEvent{session_id, ++seq, second + 0.75, "stride", R"({"n":)" + std::to_string(second) + "}"});
    events += 2;
  }
};

}  // namespace physiod::test
