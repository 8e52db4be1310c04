#pragma once

// The second half of the thesis's chapter-10 workflow: gains tuned on a model identified from the
// rig's logs, checked on derrick's physical model of that rig (the job's [rig]) before they go to
// the rig itself. Each scenario is simulated with the tuned gains on both plants; the physical one
// gets the gravity compensation the identified model's deviations are taken about (3.19).

#include <vector>

#include <nlohmann/json.hpp>

#include "support/output_directory.h"
#include "support/report.h"
#include "tune/tune_outputs.h"

namespace derrick::app {

/// For a job whose plant is identified ([plant] check_on_rig, on by default): simulates `tuned` on
/// the physical rig per scenario, adds summary["rig_check"] (per scenario the metrics on the
/// identified model and on the rig), a report section with the table, and a figure per scenario
/// (response_on_rig_<scenario>): the reference, the tuned loop on both plants, and their
/// difference on its own axis. Nothing when the plant is derrick's own rig.
void WriteRigCheck(const TuneSpec& spec, const std::vector<BeforeAfter>& runs, const std::vector<double>& tuned,
                   OutputDirectory& dir, nlohmann::json& summary, ReportBuilder& report);

}  // namespace derrick::app
