// Least-squares circle of known radius from the edge points of one or more
// views (paper section 5, eqs. 27-30): minimises the whitened Sampson
// distances of every edge point to the circle's image conic in its view
// (estimation/closed_form/circle_edge_cost.h), over the centre and the unit normal (on
// ceres::SphereManifold<3>) in a reference frame, typically camera 1 with
// camera_from_reference of the other views from the arm's forward
// kinematics (eq. 30). Start it from DisambiguateCircleTwoViews' combined
// circle (estimation/closed_form/circle_pose.h).
//
// Gauge: none is left. A known radius fixes the scale, the centre's 3 and
// the normal's 2 degrees of freedom are all observed (one view already
// determines them locally; the two-fold ambiguity is resolved by the start).
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_CIRCLE_REFINE_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_CIRCLE_REFINE_H_

#include <array>
#include <memory>
#include <vector>

#include <ceres/problem.h>
#include <Eigen/Core>

#include "estimation/dataset/dataset.h"
#include "geometry/rigid3.h"
#include "geometry/status.h"

namespace activecal {

struct CircleView {
  std::vector<Eigen::Vector2d> edge;  // undistorted pixels of the pinhole
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Rigid3d camera_from_reference;
};

struct CircleRefineOptions {
  double sigma_px = 1.0;      // edge point standard deviation: residuals are whitened by it
  double huber_sigmas = 0.0;  // > 0: Huber loss at this many sigmas
  int max_iterations = 100;
  double function_tolerance = 1e-14;
  double gradient_tolerance = 1e-16;
  double parameter_tolerance = 1e-14;
  Status Validate() const {
    if (!(sigma_px > 0.0 && huber_sigmas >= 0.0 && max_iterations > 0)) {
      return Status::Error("sigma_px must be > 0, huber_sigmas >= 0 and max_iterations > 0");
    }
    return Status::Ok();
  }
};

struct CircleRefineSummary {
  Circle3d circle;  // reference frame
  double initial_rms_px = 0.0;  // RMS Sampson distance of all edge points
  double final_rms_px = 0.0;
  int iterations = 0;
  bool converged = false;
};

struct CircleRefineProblem {
  std::array<double, 3> center{};
  std::array<double, 3> normal{};
  double radius = 0.0;
  ceres::Problem problem;
};

StatusOr<std::unique_ptr<CircleRefineProblem>> BuildCircleRefineProblem(
    const std::vector<CircleView>& views, const Circle3d& initial,
    const CircleRefineOptions& options = {});

StatusOr<CircleRefineSummary> SolveCircleRefineProblem(CircleRefineProblem* problem,
                                                       const CircleRefineOptions& options = {});

// Build + Solve.
StatusOr<CircleRefineSummary> RefineCircle(const std::vector<CircleView>& views,
                                           const Circle3d& initial,
                                           const CircleRefineOptions& options = {});

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_CIRCLE_REFINE_H_
