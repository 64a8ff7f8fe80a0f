// The residual block of the joint refinement: the features of one kind in
// one view (one observation), all sharing its frame chain (eqs. 6-8,
// estimation/refine/chain.h). The chain and its derivative are evaluated
// once per view (EvaluateChain: Jets over the view's few pose and joint
// parameters); every feature then gives its residuals (each whitened by its
// sigma) and their derivatives with respect to the 12 entries of
// camera_from_landmark and the 9 intrinsics, and the chain rule joins the
// two. No landmark point, observed pixel or fixed base_from_hand ever becomes
// a Jet, and the chain is not recomputed per feature.
//
// `Feature` provides
//   static constexpr int kResiduals;  // per feature, or Eigen::Dynamic
//   int num_residuals() const;
//   bool Evaluate(const double* intrinsics, const ViewGeometry& view,
//                 const Matrix34d& camera_from_landmark, double* residuals,
//                 double* d_chain /* num_residuals x 12, row-major, or null */,
//                 double* d_intrinsics /* num_residuals x 9, row-major, or null */) const;
// (false: the feature cannot be evaluated here, e.g. behind the camera).
//
// Blocks, as ChainCostBlock: station, hand_from_camera, intrinsics,
// landmark and, with the arm in the problem, joint_offsets and joints.
// Robust losses act per residual block, so a feature under a robust loss
// gets a ViewCost of its own (estimation/refine/problem.cc); without one,
// the whole view's features of that kind share one block.
#ifndef ACTIVECAL_ESTIMATION_REFINE_COSTS_VIEW_COST_H_
#define ACTIVECAL_ESTIMATION_REFINE_COSTS_VIEW_COST_H_

#include <algorithm>
#include <array>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <ceres/cost_function.h>

#include "estimation/refine/chain.h"

namespace activecal {

template <typename Feature>
class ViewCost : public ceres::CostFunction {
 public:
  ViewCost(ViewGeometry view, std::vector<Feature> features)
      : view_(std::move(view)), features_(std::move(features)) {
    num_joints_ = view_.uses_arm() ? view_.arm->num_joints() : 0;
    int residuals = 0;
    for (const Feature& f : features_) {
      first_residual_.push_back(residuals);
      residuals += f.num_residuals();
      max_feature_residuals_ = std::max(max_feature_residuals_, f.num_residuals());
    }
    set_num_residuals(residuals);
    std::vector<int32_t>* sizes = mutable_parameter_block_sizes();
    *sizes = {view_.station_size(), kPoseBlockSize, kIntrinsicsSize, kPoseBlockSize};
    if (view_.uses_arm()) {
      sizes->push_back(num_joints_);
      sizes->push_back(num_joints_);
    }
  }

  static ceres::CostFunction* Create(ViewGeometry view, std::vector<Feature> features) {
    return new ViewCost(std::move(view), std::move(features));
  }

  const std::vector<Feature>& features() const { return features_; }
  // Where feature i's residuals start in the block's residual vector.
  int first_residual(int i) const { return first_residual_[i]; }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int num_blocks = view_.uses_arm() ? kMaxCostBlocks : 4;
    std::array<bool, kMaxCostBlocks> want{};
    bool any_chain = false;
    for (int b = 0; b < num_blocks; ++b) {
      want[b] = jacobians != nullptr && jacobians[b] != nullptr;
      if (b != kIntrinsicsBlock) any_chain = any_chain || want[b];
    }
    ChainDerivative chain;
    EvaluateChain(view_, num_joints_, parameters, want, &chain);
    const double* intrinsics = parameters[kIntrinsicsBlock];
    double* d_intrinsics_all = want[kIntrinsicsBlock] ? jacobians[kIntrinsicsBlock] : nullptr;
    // d r / d(camera_from_landmark) of one feature; with Feature::kResiduals
    // fixed the product below has fixed sizes.
    using ChainRows = Eigen::Matrix<double, Feature::kResiduals, 12, Eigen::RowMajor>;
    ChainRows d_chain;
    if (Feature::kResiduals == Eigen::Dynamic) d_chain.resize(max_feature_residuals_, 12);
    for (size_t i = 0; i < features_.size(); ++i) {
      const Feature& f = features_[i];
      const int m = f.num_residuals();
      const int row = first_residual_[i];
      if (Feature::kResiduals == Eigen::Dynamic) d_chain.resize(m, 12);
      double* d_intrinsics = d_intrinsics_all != nullptr ? d_intrinsics_all + kIntrinsicsSize * row : nullptr;
      if (!f.Evaluate(intrinsics, view_, chain.camera_from_landmark, residuals + row,
                      any_chain ? d_chain.data() : nullptr, d_intrinsics)) {
        return false;
      }
      if (!any_chain) continue;
      for (int b = 0; b < num_blocks; ++b) {
        if (b == kIntrinsicsBlock || !want[b]) continue;
        const int size = chain.size[b];
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> j(
            jacobians[b] + static_cast<size_t>(row) * size, m, size);
        // Coefficient-wise: a 2 x 12 by 12 x 7 product is too small for GEMM.
        j.noalias() = d_chain.lazyProduct(chain.jacobian.middleCols(chain.first_column[b], size));
      }
    }
    return true;
  }

 private:
  ViewGeometry view_;
  std::vector<Feature> features_;
  std::vector<int> first_residual_;
  int num_joints_ = 0;
  int max_feature_residuals_ = 1;
};

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_REFINE_COSTS_VIEW_COST_H_
