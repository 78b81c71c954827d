#pragma once
/// \file
/// `report`: one self-contained HTML page of the whole analysis, a front over the application
/// layer (its options, ReportOptions, are declared with the others in app/analyses.hpp and listed
/// in app/option_fields.hpp); its sections are in src/report/ (sections.hpp).

#include "app/analyses.hpp"

namespace tricept::app {

/// Checks the options (the calibration document, --iso230-2 and --spec-230, the cube against the
/// workspace) before any work, runs every section's analyses (a progress bar; SIGINT or the
/// token stops it), and writes the page (and the buyer's summary page, the PDF) atomically.
Result report(const Config& config, const ReportOptions& o);

}  // namespace tricept::app
