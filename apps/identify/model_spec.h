#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "derrick/identification/narx_fit.h"
#include "derrick/identification/nonlinear_state_space_fit.h"
#include "derrick/identification/nonlinearity.h"
#include "derrick/identification/oe_model.h"
#include "job/job_table.h"

namespace derrick::app {

/// One [[model]] of an identify job.
///   type = "oe" (transfer function B/F, nb nf nk), "hw" (Hammerstein–Wiener: input = "pwlinear(10)",
///   output = "unitgain", nb nf nk), "wh" (Wiener–Hammerstein: nb nf nk, nonlinearity, nb2 nf2 nk2),
///   "narx" (polynomial NARX, any number of inputs and outputs: ny nu nk, each one integer or one row
///   per output, degree, max_terms, criterion, err_tolerance),
///   "nlss" (polynomial nonlinear state space, any number of inputs and outputs: states,
///   state_degree, output_degree, feedthrough)
struct ModelSpec {
  std::string name, type;
  identification::OeOrders orders, second;
  identification::NonlinearitySpec input, output, middle;
  identification::NarxSpec narx;  ///< type "narx" (its sample_time is the job's)
  /// type "narx": candidate lags ny = nu, the one with the lowest free-run BIC on the estimation
  /// records kept (narx_order_selection.h); empty: the spec's ny and nu.
  std::vector<int> narx_lags;
  identification::NonlinearStateSpaceSpec nlss;  ///< type "nlss"
  std::vector<double> known_poles;  ///< type "oe": poles held fixed (counted in nf), e.g. [1.0]
  /// The experiment groups the model is fitted on (empty: every group): a structure meant for one
  /// experiment only, such as an integrator for an open-loop record.
  std::vector<std::string> groups;
  /// type "oe" and "nlss": estimate an output offset, overriding [identify] offset for this model.
  std::optional<bool> offset;

  bool FitsGroup(const std::string& group) const {
    return groups.empty() || std::find(groups.begin(), groups.end(), group) != groups.end();
  }
};

/// The channels the models map: the first experiment's inputs and outputs.
struct ModelChannels {
  std::vector<std::string> inputs, outputs;
};

/// `groups`: the experiment groups of the job, which a model's `groups` must name. `channels`: what
/// a NARX model's per-output lag rows (ny, nu, nk as rows or as a table keyed by output) must fit.
std::vector<ModelSpec> ReadModels(const JobTable& root, const std::vector<std::string>& groups, const ModelChannels& channels);

}  // namespace derrick::app
