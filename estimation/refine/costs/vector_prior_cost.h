// Gaussian prior on a vector parameter block, (x - x0) / sigma per entry:
// the joint encoder noise (x = an observation's true joint angles, x0 = the
// reported ones, sigma = encoder sigma) and the joint offset prior (x = the
// offsets, x0 = 0, sigma = prior sigma). The size is the arm's joint count,
// known at run time only, hence the dynamic cost.
#ifndef ACTIVECAL_ESTIMATION_REFINE_COSTS_VECTOR_PRIOR_COST_H_
#define ACTIVECAL_ESTIMATION_REFINE_COSTS_VECTOR_PRIOR_COST_H_

#include <Eigen/Core>
#include <ceres/dynamic_autodiff_cost_function.h>

namespace activecal {

class VectorPriorCost {
 public:
  VectorPriorCost(Eigen::VectorXd mean, double sigma)
      : mean_(std::move(mean)), inv_sigma_(1.0 / sigma) {}

  template <typename T>
  bool operator()(T const* const* blocks, T* residuals) const {
    for (int i = 0; i < mean_.size(); ++i) {
      residuals[i] = (blocks[0][i] - T(mean_[i])) * T(inv_sigma_);
    }
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::VectorXd& mean, double sigma) {
    auto* cost = new ceres::DynamicAutoDiffCostFunction<VectorPriorCost, 8>(
        new VectorPriorCost(mean, sigma));
    cost->AddParameterBlock(static_cast<int>(mean.size()));
    cost->SetNumResiduals(static_cast<int>(mean.size()));
    return cost;
  }

 private:
  Eigen::VectorXd mean_;
  double inv_sigma_;
};

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_COSTS_VECTOR_PRIOR_COST_H_
