// The breaths of whippr's example_cosmed record as plain numbers
// (tests/data/whippr/example_cosmed_bxb.csv: t_s, Rf_bpm, VT_l, VE_lmin, VO2_mlmin,
// VCO2_mlmin), for the tests of the live breath stages.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <sstream>
#include <string>

#include "model/signal/resample.h"
#include "tests/support/test_data.h"

namespace physiod::test {

// VO2 (ml/min) against t (s).
inline signal::Series whippr_vo2() {
  std::istringstream in(read_test_data("whippr/example_cosmed_bxb.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t_s,Rf_bpm,VT_l,VE_lmin,VO2_mlmin,VCO2_mlmin") << "changed: tests/data/whippr/example_cosmed_bxb.csv";
  signal::Series s;
  constexpr std::size_t kT = 0, kVo2 = 4;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell;
    std::array<double, 6> v{};
    for (double& x : v) {
      std::getline(row, cell, ',');
      x = std::stod(cell);
    }
    s.t_s.push_back(v[kT]);
    s.value.push_back(v[kVo2]);
  }
  return s;
}

}  // namespace physiod::test
