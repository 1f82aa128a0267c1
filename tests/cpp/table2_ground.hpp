#pragma once
// The paper's Table 2 ground (a 2 m layer, E = 30 MPa, over a half-space of 360 MPa, loss
// factors 0.1) under a track of contact width 2.7 m, as several C++ tests use it.
#include <memory>

#include "railvib/ground/layered_ground.hpp"
#include "railvib/ground/layered_ground_under_track.hpp"

inline std::shared_ptr<const railvib::ground::LayeredGroundUnderTrack> table2_ground() {
  using namespace railvib::ground;
  LayeredGround g({Layer{Material{30e6, 0.47, 1550.0, 0.1}, 2.0}}, Material{360e6, 0.49, 2000.0, 0.1});
  return std::make_shared<LayeredGroundUnderTrack>(g, 1.35, 1e-5);
}
