#include "apps/common/options_flags.h"

#include <thread>

namespace activecal::app {

Status ApplyParameterFlags(const std::string& free, const std::string& fix, ParameterSelection* parameters) {
  if (Status s = parameters->Apply(free, true); !s.ok()) return Status::Error("--free: " + s.message());
  if (Status s = parameters->Apply(fix, false); !s.ok()) return Status::Error("--fix: " + s.message());
  return Status::Ok();
}

StatusOr<LossSpec> LossFromFlags(const std::string& loss, double loss_scale_px) {
  const auto type = ParseLossType(loss);
  if (!type.ok()) return Status::Error("--loss: " + type.message());
  return LossSpec{*type, loss_scale_px};
}

void ApplyPriorFlags(const PriorFlags& flags, PriorOptions* priors) {
  priors->odometry_sigma_xy_m = flags.odometry_sigma_xy_m;
  priors->odometry_sigma_theta_rad = flags.odometry_sigma_theta_rad;
  priors->floor_sigma_m = flags.floor_sigma_m;
  priors->floor_sigma_rad = flags.floor_sigma_rad;
  priors->floor_height_m = flags.floor_height_m;
}

int ThreadsFromFlag(int threads) {
  if (threads != 0) return threads;
  const unsigned cores = std::thread::hardware_concurrency();
  return cores == 0 ? 1 : static_cast<int>(cores);
}

Status ApplyRefineFlags(const RefineFlags& flags, RefineOptions* options) {
  if (Status s = ApplyParameterFlags(flags.free, flags.fix, &options->parameters); !s.ok()) return s;
  const auto loss = LossFromFlags(flags.loss, flags.loss_scale_px);
  if (!loss.ok()) return loss.status();
  options->measurement.SetAllLosses(loss->type, loss->scale_px);
  options->measurement.sigma_px = flags.sigma_px;
  ApplyPriorFlags(flags.priors, &options->priors);
  options->solver.threads = ThreadsFromFlag(flags.threads);
  options->solver.max_iterations = flags.max_iterations;
  options->observability.fix_unobservable = flags.fix_unobservable;
  return options->Validate();
}

Status ApplyPlannerFlags(const PlannerFlags& flags, PosturePlannerOptions* planner) {
  planner->num_candidates = flags.candidates;
  planner->search_rounds = flags.search_rounds;
  const auto criterion = ParsePostureCriterion(flags.criterion);
  if (!criterion.ok()) return Status::Error("--" + flags.criterion_flag + ": " + criterion.message());
  planner->criterion = *criterion;
  return Status::Ok();
}

}  // namespace activecal::app
