#include "activecal/options_flags.h"

#include <sstream>
#include <thread>
#include <vector>

namespace activecal::app {

namespace {

// The parameters a comma-separated list names (unknown names are the
// caller's ParameterSelection::Apply to refuse).
std::vector<RefineParameter> Named(const std::string& names) {
  std::vector<RefineParameter> out;
  std::stringstream stream(names);
  std::string name;
  while (std::getline(stream, name, ',')) {
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    if (const auto p = ParseRefineParameter(name); p.ok()) out.push_back(*p);
  }
  return out;
}

}  // namespace

Status ApplyParameterFlags(const std::string& free, const std::string& fix, ParameterSelection* parameters) {
  if (Status s = parameters->Apply(free, true); !s.ok()) return Status::Error("--free: " + s.message());
  if (Status s = parameters->Apply(fix, false); !s.ok()) return Status::Error("--fix: " + s.message());
  // A parameter both freed and fixed would silently end up fixed.
  for (RefineParameter f : Named(free)) {
    for (RefineParameter x : Named(fix)) {
      if (f == x) {
        return Status::Error(std::string("--free and --fix both name ") + RefineParameterName(f) +
                             ": give it to one of them");
      }
    }
  }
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
  const std::string candidates = "--" + flags.candidates_flag, rounds = "--" + flags.search_rounds_flag;
  if (flags.candidates < 1) return Status::Error(candidates + ": must be at least 1, got " + std::to_string(flags.candidates));
  if (flags.candidates > kMaxPlannerCandidates) {
    return Status::Error(candidates + ": must be at most " + std::to_string(kMaxPlannerCandidates) +
                         " (datasets/FORMAT.md, Limits), got " + std::to_string(flags.candidates));
  }
  if (flags.search_rounds < 0) return Status::Error(rounds + ": must not be negative");
  if (flags.search_rounds > kMaxPlannerSearchRounds) {
    return Status::Error(rounds + ": must be at most " + std::to_string(kMaxPlannerSearchRounds) +
                         " (datasets/FORMAT.md, Limits), got " + std::to_string(flags.search_rounds));
  }
  if (static_cast<int64_t>(flags.candidates) * (1 + flags.search_rounds) > kMaxPlannerCandidatesTotal) {
    return Status::Error(candidates + " x (1 + " + rounds + "): must be at most " +
                         std::to_string(kMaxPlannerCandidatesTotal) + " candidates in all (datasets/FORMAT.md, "
                         "Limits), got " + std::to_string(static_cast<int64_t>(flags.candidates) * (1 + flags.search_rounds)));
  }
  planner->num_candidates = flags.candidates;
  planner->search_rounds = flags.search_rounds;
  const auto criterion = ParsePostureCriterion(flags.criterion);
  if (!criterion.ok()) return Status::Error("--" + flags.criterion_flag + ": " + criterion.message());
  planner->criterion = *criterion;
  return Status::Ok();
}

}  // namespace activecal::app
