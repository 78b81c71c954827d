#pragma once
/// \file
/// Entry header of layer 4 (with layers 0-3): the analyses over the workspace. The sweep of
/// U_y over a cube along rays of fixed (alpha, beta) with both of the paper's methods (eq. 24),
/// the maps on the cube's faces, the rod ranges and the largest inscribed cube, Monte Carlo
/// (JCGM 101) with the GUM validation, certified bounds by interval branch and bound, and the
/// stiffness's extrema over a box.
/// Heavy in header-only mode (nested Jets, intervals): the CLI, the tests and the benchmarks
/// link `tricept::compiled`, where these headers only declare (docs/library.md, "Build modes").

#include "tricept/uncertainty.hpp"
#include "tricept/workspace/cube.hpp"
#include "tricept/workspace/inscribed_cube.hpp"
#include "tricept/sweep/functions.hpp"
#include "tricept/sweep/sweep.hpp"
#include "tricept/sweep/face_map.hpp"
#include "tricept/uncertainty/monte_carlo.hpp"
#include "tricept/certify/certify.hpp"
#include "tricept/certify/cube_bound.hpp"
#include "tricept/analysis/design_metrics.hpp"
#include "tricept/stiffness/extremum.hpp"
