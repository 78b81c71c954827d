#pragma once
/// \file
/// The two build modes of the heavy analyses (sweep, maps, Monte Carlo, workspace, certification,
/// the autodiff sensitivities), after CLI11's precompiled mode:
///  - header-only (the default): each heavy header includes its definitions (`*.txx`), marked
///    `inline`; nothing to link but Eigen and Ceres' headers.
///  - compiled (`TRICEPT_COMPILED` defined, as linking the CMake target `tricept::compiled` does):
///    the headers only declare, and the definitions come from the library, compiled once. A file
///    that includes an analysis header then parses no nested Jet or interval code.
/// Both modes give the same results; see docs/library.md, "Build modes".

#if defined(TRICEPT_COMPILED)
#define TRICEPT_INLINE
#else
#define TRICEPT_INLINE inline
#endif
