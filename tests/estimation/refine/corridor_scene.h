// The bundled corridor scenario (datasets/scenarios/corridor.yaml) at a
// given pixel noise, for the tests of the seed policy and the search.
#ifndef ACTIVECAL_TESTS_ESTIMATION_REFINE_CORRIDOR_SCENE_H_
#define ACTIVECAL_TESTS_ESTIMATION_REFINE_CORRIDOR_SCENE_H_

#include <string>

#include <gtest/gtest.h>

#include "estimation/simulation/simulate.h"

namespace activecal {

inline Scenario CorridorScenario(double noise_px) {
  auto s = ReadScenario(std::string(ACTIVECAL_SOURCE_DIR) + "/datasets/scenarios/corridor.yaml");
  EXPECT_TRUE(s.ok()) << s.message();
  Scenario out = s.ok() ? *s : Scenario();
  out.noise_px = noise_px;
  return out;
}

}  // namespace activecal

#endif  // ACTIVECAL_TESTS_ESTIMATION_REFINE_CORRIDOR_SCENE_H_
