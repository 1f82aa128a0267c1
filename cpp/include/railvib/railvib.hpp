#pragma once
/// @file railvib.hpp
/// @brief The whole public engine in one include: every header under railvib/ but detail/
/// (the implementation's helpers). Kept complete by the CTest check
/// tests/cpp/check_umbrella_header.cmake; each header also compiles on its own.
///
/// Namespaces: railvib (types, conventions, the interrupt hook, the thread budget), railvib::ground, railvib::track,
/// railvib::moving_load, railvib::vehicle. SI units throughout (conventions.hpp).

#include "railvib/conventions.hpp"
#include "railvib/ground/batched_compliance.hpp"
#include "railvib/ground/compliance_table.hpp"
#include "railvib/ground/dispersion.hpp"
#include "railvib/ground/ground_under_track.hpp"
#include "railvib/ground/halfspace_stiffness_matrix.hpp"
#include "railvib/ground/layer_stiffness_matrix.hpp"
#include "railvib/ground/layered_ground.hpp"
#include "railvib/ground/layered_ground_stiffness.hpp"
#include "railvib/ground/layered_ground_under_track.hpp"
#include "railvib/ground/soil_layer.hpp"
#include "railvib/ground/strip_load_integrals.hpp"
#include "railvib/ground/tabulated_ground_under_track.hpp"
#include "railvib/ground/thin_layer_method.hpp"
#include "railvib/ground/undamped_stiffness.hpp"
#include "railvib/ground/vertical_wavenumbers.hpp"
#include "railvib/ground/winkler_foundation.hpp"
#include "railvib/interrupt.hpp"
#include "railvib/moving_load/moving_load_fft.hpp"
#include "railvib/thread_budget.hpp"
#include "railvib/track/beam.hpp"
#include "railvib/track/track_ground_coupling.hpp"
#include "railvib/track/track_stack.hpp"
#include "railvib/types.hpp"
#include "railvib/vehicle/wheel_rail_coupling.hpp"
