// Orthogonal distance of one edge point to an ellipse, as a Ceres cost
// (the geometric conic fit of paper section 5, eqs. 27-29, refined).
//
// The ellipse is parameterised by its centre, semi-axes and orientation,
//   ellipse = [cx, cy, a, b, angle],
// and each edge point p_i carries one latent angle phi_i, its foot point
//   x(phi_i) = c + R(angle) [a cos phi_i, b sin phi_i]^T.
// The residual (p_i - x(phi_i)) / sigma has, at its minimum over phi_i, the
// norm of the orthogonal point-to-ellipse distance, so minimising the sum
// over the ellipse and all phi_i is the orthogonal-distance (geometric)
// least-squares fit (Gander, Golub and Strebel, "Least-squares fitting of
// circles and ellipses", BIT 34, 1994).
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_ELLIPSE_POINT_COST_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_ELLIPSE_POINT_COST_H_

#include <cmath>

#include <ceres/autodiff_cost_function.h>
#include <Eigen/Core>

namespace activecal {

constexpr int kEllipseParameterSize = 5;  // cx, cy, a, b, angle

class EllipsePointCost {
 public:
  EllipsePointCost(const Eigen::Vector2d& point, double sigma_px)
      : point_(point), inv_sigma_(1.0 / sigma_px) {}

  template <typename T>
  bool operator()(const T* const ellipse, const T* const phi, T* residuals) const {
    using std::cos;
    using std::sin;
    const T ca = cos(ellipse[4]), sa = sin(ellipse[4]);
    const T ex = ellipse[2] * cos(phi[0]);
    const T ey = ellipse[3] * sin(phi[0]);
    const T fx = ellipse[0] + ca * ex - sa * ey;
    const T fy = ellipse[1] + sa * ex + ca * ey;
    residuals[0] = (T(point_.x()) - fx) * inv_sigma_;
    residuals[1] = (T(point_.y()) - fy) * inv_sigma_;
    return true;
  }

  // sigma_px: the edge points' standard deviation (pixels) whitening the residual.
  static ceres::CostFunction* Create(const Eigen::Vector2d& point, double sigma_px) {
    return new ceres::AutoDiffCostFunction<EllipsePointCost, 2, kEllipseParameterSize, 1>(
        new EllipsePointCost(point, sigma_px));
  }

 private:
  Eigen::Vector2d point_;
  double inv_sigma_;
};

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_ELLIPSE_POINT_COST_H_
